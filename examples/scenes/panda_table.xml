<!-- Written by examples/scenes/make_panda_table.py from example-robot-data's Panda URDF: see its docstring. -->
<mujoco model="panda_table">
  <compiler angle="radian" autolimits="true" />
  <option timestep="0.0005" integrator="implicitfast" cone="elliptic" />
  <default>
    <default class="link">
      <geom type="capsule" size="0.045" contype="0" conaffinity="0" group="1" density="0" rgba="0.92 0.92 0.95 1" />
    </default>
    <default class="tool">
      <geom contype="0" conaffinity="0" rgba="0.3 0.3 0.3 1" />
    </default>
  </default>
  <worldbody>
    <light pos="0.3 -0.5 2.0" dir="0 0.3 -1" directional="true" />
    <geom name="floor" type="plane" size="2 2 0.05" rgba="0.6 0.6 0.6 1" />
    <body name="table" pos="0.30 0 0.4">
      <geom name="table_top" type="box" size="0.55 0.45 0.02" pos="0 0 -0.02" rgba="0.75 0.6 0.45 1" />
      <geom type="box" size="0.025 0.025 0.19" pos="-0.5 -0.4 -0.23" contype="0" conaffinity="0" rgba="0.5 0.4 0.3 1" />
      <geom type="box" size="0.025 0.025 0.19" pos="-0.5 0.4 -0.23" contype="0" conaffinity="0" rgba="0.5 0.4 0.3 1" />
      <geom type="box" size="0.025 0.025 0.19" pos="0.5 -0.4 -0.23" contype="0" conaffinity="0" rgba="0.5 0.4 0.3 1" />
      <geom type="box" size="0.025 0.025 0.19" pos="0.5 0.4 -0.23" contype="0" conaffinity="0" rgba="0.5 0.4 0.3 1" />
    </body>
    <body name="panda_link0" pos="-0.1 0.05 0.4" quat="0.991444861374 0 0 0.13052619222">
      <inertial pos="-0.041018 -0.00014 0.049974" mass="0.629769" fullinertia="0.00315 0.00388 0.004285 8.2904e-07 0.00015 8.2299e-06" />
      <geom class="link" fromto="0 0 0 0 0 0.333" />
      <geom class="link" type="sphere" size="0.06" />
      <body name="panda_link1" pos="0 0 0.333" quat="1 0 0 0">
        <inertial pos="0.003875 0.002081 -0.04762" mass="4.970684" fullinertia="0.70337 0.70661 0.009117 -0.000139 0.006772 0.019169" />
        <joint name="panda_joint1" axis="0 0 1" range="-2.8973 2.8973" armature="0.1" damping="1" />
        <geom class="link" type="sphere" size="0.06" />
        <body name="panda_link2" pos="0 0 0" quat="0.707106781187 -0.707106781187 0 0">
          <inertial pos="-0.003141 -0.02872  0.003495" mass="0.646926" fullinertia="0.007962 0.02811 0.025995 -0.003925 0.010254 0.000704" />
          <joint name="panda_joint2" axis="0 0 1" range="-1.7628 1.7628" armature="0.1" damping="1" />
          <geom class="link" fromto="0 0 0 0 -0.316 0" />
          <geom class="link" type="sphere" size="0.06" />
          <body name="panda_link3" pos="0 -0.316 0" quat="0.707106781187 0.707106781187 0 0">
            <inertial pos="2.7518e-02 3.9252e-02 -6.6502e-02" mass="3.228604" fullinertia="0.037242 0.036155 0.01083 -0.004761 -0.011396 -0.012805" />
            <joint name="panda_joint3" axis="0 0 1" range="-2.8973 2.8973" armature="0.1" damping="1" />
            <geom class="link" fromto="0 0 0 0.0825 0 0" />
            <geom class="link" type="sphere" size="0.06" />
            <body name="panda_link4" pos="0.0825 0 0" quat="0.707106781187 0.707106781187 0 0">
              <inertial pos="-5.317e-02 1.04419e-01 2.7454e-02" mass="3.587895" fullinertia="0.025853 0.019552 0.028323 0.007796 -0.001332 0.008641" />
              <joint name="panda_joint4" axis="0 0 1" range="-3.0718 -0.0698" armature="0.1" damping="1" />
              <geom class="link" fromto="0 0 0 -0.0825 0.384 0" />
              <geom class="link" type="sphere" size="0.06" />
              <body name="panda_link5" pos="-0.0825 0.384 0" quat="0.707106781187 -0.707106781187 0 0">
                <inertial pos="-1.1953e-02 4.1065e-02 -3.8437e-02" mass="1.225946" fullinertia="0.035549 0.029474 0.008627 -0.002117 -0.004037 0.000229" />
                <joint name="panda_joint5" axis="0 0 1" range="-2.8973 2.8973" armature="0.1" damping="1" />
                <geom class="link" type="sphere" size="0.06" />
                <body name="panda_link6" pos="0 0 0" quat="0.707106781187 0.707106781187 0 0">
                  <inertial pos="6.0149e-02 -1.4117e-02 -1.0517e-02" mass="1.666555" fullinertia="0.001964 0.004354 0.005433 0.000109 -0.001158 0.000341" />
                  <joint name="panda_joint6" axis="0 0 1" range="-0.0175 3.7525" armature="0.1" damping="1" />
                  <geom class="link" fromto="0 0 0 0.088 0 0" />
                  <geom class="link" type="sphere" size="0.06" />
                  <body name="panda_link7" pos="0.088 0 0" quat="0.707106781187 0.707106781187 0 0">
                    <inertial pos="1.0517e-02 -4.252e-03 6.1597e-02" mass="0.735522" fullinertia="0.012516 0.010027 0.004815 -0.000428 -0.001196 -0.000741" />
                    <joint name="panda_joint7" axis="0 0 1" range="-2.8973 2.8973" armature="0.1" damping="1" />
                    <geom class="link" type="sphere" size="0.06" />
                    <body name="wiper" pos="0 0 0.107" quat="0.923879532511 0 0 -0.382683432365">
                      <site name="ft_sensor" size="0.01" rgba="1 0.5 0 1" />
                      <geom class="tool" name="holder" type="cylinder" size="0.02 0.01" pos="0 0 0.01" mass="0.015" />
                      <geom class="tool" name="pad" type="box" size="0.025 0.025 0.005" pos="0 0 0.025" mass="0.015" rgba="0.2 0.5 0.9 1" />
                      <site name="pad_tcp" pos="0 0 0.03" size="0.005" rgba="1 0 0 1" />
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <contact>
    <pair geom1="pad" geom2="table_top" condim="3" friction="0.4 0.4 0.005 0.0001 0.0001" solref="0.05 1" solimp="0.5 0.5 0.002" solreffriction="0 -1" />
  </contact>
  <actuator>
    <motor name="motor1" joint="panda_joint1" gear="100" ctrlrange="-0.87 0.87" />
    <motor name="motor2" joint="panda_joint2" gear="100" ctrlrange="-0.87 0.87" />
    <motor name="motor3" joint="panda_joint3" gear="100" ctrlrange="-0.87 0.87" />
    <motor name="motor4" joint="panda_joint4" gear="100" ctrlrange="-0.87 0.87" />
    <motor name="motor5" joint="panda_joint5" gear="50" ctrlrange="-0.24 0.24" />
    <motor name="motor6" joint="panda_joint6" gear="50" ctrlrange="-0.24 0.24" />
    <motor name="motor7" joint="panda_joint7" gear="50" ctrlrange="-0.24 0.24" />
  </actuator>
  <sensor>
    <force name="wrist_force" site="ft_sensor" />
    <torque name="wrist_torque" site="ft_sensor" />
  </sensor>
  <keyframe>
    <key name="home" qpos="-0.427358 0.575544 0.215692 -2.52993 0.120031 3.096473 0.419793" />
  </keyframe>
</mujoco>
