<?xml version="1.0"?>
<!--
  Three-link planar arm with a light distal link (issue 20): the case where
  the inertia that a floor meets, W_nn = 1/(n^T W^-1 n), changes by about 3x
  along a short path, because the light third link takes most of the motion.

  Parameters (hic's own arm; robots/planar_3link/README.md says why):
    link lengths    l1 = 0.40 m, l2 = 0.35 m, l3 = 0.20 m
    link masses     m1 = 3.0 kg, m2 = 2.0 kg, m3 = 0.4 kg
    actuator limits 60 / 30 / 10 N m (URDF effort limits)
    joint limits    +-pi rad, velocity 10 rad/s, no joint damping or friction
    centres of mass at mid-link
    inertias        slender rods: I = m L^2 / 12 about the axes normal to the
                    rod; a small 1e-6 kg m^2 about the rod axis
    plane           the arm moves in the x-y plane of the base frame, all
                    joints turn about z; the arm is vertical with gravity
                    along -y, which a URDF cannot state: hic.load_robot loads
                    this file with gravity (0, -9.81, 0) m/s^2.
  The end-effector frame "ee" is at the tip of link 3.
-->
<robot name="planar_3link">
  <material name="base_grey"><color rgba="0.35 0.35 0.38 1.0"/></material>
  <material name="link_blue"><color rgba="0.20 0.45 0.80 1.0"/></material>
  <material name="link_orange"><color rgba="0.90 0.55 0.15 1.0"/></material>
  <material name="link_green"><color rgba="0.25 0.70 0.35 1.0"/></material>
  <material name="tip_red"><color rgba="0.85 0.15 0.15 1.0"/></material>

  <link name="base_link">
    <visual>
      <geometry><cylinder radius="0.03" length="0.04"/></geometry>
      <material name="base_grey"/>
    </visual>
  </link>

  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159" upper="3.14159" effort="60.0" velocity="10.0"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>

  <link name="link1">
    <inertial>
      <origin xyz="0.2 0 0" rpy="0 0 0"/>
      <mass value="3.0"/>
      <!-- slender rod: 3.0 * 0.40^2 / 12 = 0.04 -->
      <inertia ixx="1e-6" ixy="0" ixz="0" iyy="0.04" iyz="0" izz="0.04"/>
    </inertial>
    <visual>
      <origin xyz="0.2 0 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.018" length="0.40"/></geometry>
      <material name="link_blue"/>
    </visual>
  </link>

  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.40 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159" upper="3.14159" effort="30.0" velocity="10.0"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>

  <link name="link2">
    <inertial>
      <origin xyz="0.175 0 0" rpy="0 0 0"/>
      <mass value="2.0"/>
      <!-- slender rod: 2.0 * 0.35^2 / 12 = 0.0204166667 -->
      <inertia ixx="1e-6" ixy="0" ixz="0" iyy="0.0204166667" iyz="0" izz="0.0204166667"/>
    </inertial>
    <visual>
      <origin xyz="0.175 0 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.015" length="0.35"/></geometry>
      <material name="link_orange"/>
    </visual>
  </link>

  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.35 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159" upper="3.14159" effort="10.0" velocity="10.0"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>

  <link name="link3">
    <inertial>
      <origin xyz="0.1 0 0" rpy="0 0 0"/>
      <mass value="0.4"/>
      <!-- slender rod: 0.4 * 0.20^2 / 12 = 0.0013333333 -->
      <inertia ixx="1e-6" ixy="0" ixz="0" iyy="0.0013333333" iyz="0" izz="0.0013333333"/>
    </inertial>
    <visual>
      <origin xyz="0.1 0 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.010" length="0.20"/></geometry>
      <material name="link_green"/>
    </visual>
  </link>

  <joint name="ee_joint" type="fixed">
    <parent link="link3"/>
    <child link="ee"/>
    <origin xyz="0.20 0 0" rpy="0 0 0"/>
  </joint>

  <link name="ee">
    <visual>
      <geometry><sphere radius="0.015"/></geometry>
      <material name="tip_red"/>
    </visual>
  </link>
</robot>
