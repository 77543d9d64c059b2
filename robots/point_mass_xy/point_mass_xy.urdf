<?xml version="1.0"?>
<!--
  Point-mass Cartesian robot for the contact-stability validation of
  hic.stability (docs/make_stability_figures.py, tests/test_stability.py).

  Two prismatic joints in the x-y plane:
    joint x  carries the carriage,  m_x = 0.5 kg
    joint y  carries the end mass,  m_y = 1.0 kg
  The end-effector frame "ee" sits on the end mass. Both bodies are points
  (tiny rotational inertia), so the task-space inertia for the task "xy" is
  exactly W = diag(m_x + m_y, m_y) at every configuration and the Coriolis
  terms vanish: on the surface hic.Plane((0, 1, 0), offset), whose normal is
  +y, W_nn = m_y. Load with gravity (0, 0, -9.81) (normal to the x-y plane,
  so that eta = 0 along the task axes) and scale both masses with
  RobotModel.with_mass_scale to set W_nn.
  Effort limits are very large (no saturation), joint limits +-10 m.
-->
<robot name="point_mass_xy">
  <link name="base_link"/>

  <joint name="x" type="prismatic">
    <parent link="base_link"/>
    <child link="carriage"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-10.0" upper="10.0" effort="1e9" velocity="1e3"/>
  </joint>

  <link name="carriage">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/>
    </inertial>
  </link>

  <joint name="y" type="prismatic">
    <parent link="carriage"/>
    <child link="end_mass"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-10.0" upper="10.0" effort="1e9" velocity="1e3"/>
  </joint>

  <link name="end_mass">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/>
    </inertial>
  </link>

  <joint name="ee_joint" type="fixed">
    <parent link="end_mass"/>
    <child link="ee"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

  <link name="ee"/>
</robot>
