<?xml version="1.0"?>
<!--
  Three-link planar arm for the closed-loop bounds of tests/test_stability.py
  (a redundant arm, nv = 3, for the planar task "xy", m = 2).

    link lengths    0.30, 0.25, 0.15 m
    link masses     2.0, 1.2, 0.6 kg, centres of mass at mid-link
    inertias        slender rods, m L^2 / 12 about the axes normal to the rod,
                    1e-6 kg m^2 about the rod axis
    joints          revolute about z, limits +-3.14 rad, effort 100 N m
  The arm moves in the x-y plane with gravity along -y: load it with
  RobotModel.from_urdf(path, "ee", "xy", gravity=(0, -9.81, 0)).
  The end-effector frame "ee" is at the tip of link 3.
-->
<robot name="planar_3link">
  <link name="base_link"/>

  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14" upper="3.14" effort="100.0" velocity="10.0"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0.15 0 0" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="1e-6" ixy="0" ixz="0" iyy="0.015" iyz="0" izz="0.015"/>
    </inertial>
  </link>

  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.30 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14" upper="3.14" effort="100.0" velocity="10.0"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0.125 0 0" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="1e-6" ixy="0" ixz="0" iyy="0.00625" iyz="0" izz="0.00625"/>
    </inertial>
  </link>

  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.25 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14" upper="3.14" effort="100.0" velocity="10.0"/>
  </joint>
  <link name="link3">
    <inertial>
      <origin xyz="0.075 0 0" rpy="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="1e-6" ixy="0" ixz="0" iyy="0.001125" iyz="0" izz="0.001125"/>
    </inertial>
  </link>

  <joint name="ee_joint" type="fixed">
    <parent link="link3"/>
    <child link="ee"/>
    <origin xyz="0.15 0 0" rpy="0 0 0"/>
  </joint>
  <link name="ee"/>
</robot>
