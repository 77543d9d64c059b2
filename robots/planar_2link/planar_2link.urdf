<?xml version="1.0"?>
<!--
  Two-link planar arm of the paper "Hybrid Impedance Control for Free and
  Contact Motion", Section 4 (Fig. 4).

  From the paper:
    link lengths    l1 = 0.35 m, l2 = 0.2 m
    actuator limits tau1_max = 45 N m, tau2_max = 15 N m (URDF effort limits)

  Assumptions of hic (the paper gives no masses):
    link masses     m1 = 2.0 kg, m2 = 1.0 kg
    centres of mass at mid-link
    inertias        slender rods: I = m L^2 / 12 about the axes normal to the
                    rod; a small 1e-6 kg m^2 about the rod axis
    plane           the arm moves in the x-y plane of the base frame, both
                    joints turn about z; the arm is vertical with gravity
                    along -y, which a URDF cannot state: hic.robots loads this
                    file with gravity (0, -9.81, 0) m/s^2.
  The end-effector frame "ee" is at the tip of link 2.
-->
<robot name="planar_2link">
  <material name="base_grey"><color rgba="0.35 0.35 0.38 1.0"/></material>
  <material name="link_blue"><color rgba="0.20 0.45 0.80 1.0"/></material>
  <material name="link_orange"><color rgba="0.90 0.55 0.15 1.0"/></material>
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
    <limit lower="-3.14159" upper="3.14159" effort="45.0" velocity="10.0"/>
  </joint>

  <link name="link1">
    <inertial>
      <origin xyz="0.175 0 0" rpy="0 0 0"/>
      <mass value="2.0"/>
      <!-- slender rod: 2.0 * 0.35^2 / 12 = 0.0204166667 -->
      <inertia ixx="1e-6" ixy="0" ixz="0" iyy="0.0204166667" iyz="0" izz="0.0204166667"/>
    </inertial>
    <visual>
      <origin xyz="0.175 0 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.015" length="0.35"/></geometry>
      <material name="link_blue"/>
    </visual>
  </link>

  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.35 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159" upper="3.14159" effort="15.0" velocity="10.0"/>
  </joint>

  <link name="link2">
    <inertial>
      <origin xyz="0.1 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <!-- slender rod: 1.0 * 0.2^2 / 12 = 0.0033333333 -->
      <inertia ixx="1e-6" ixy="0" ixz="0" iyy="0.0033333333" iyz="0" izz="0.0033333333"/>
    </inertial>
    <visual>
      <origin xyz="0.1 0 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.012" length="0.2"/></geometry>
      <material name="link_orange"/>
    </visual>
  </link>

  <joint name="ee_joint" type="fixed">
    <parent link="link2"/>
    <child link="ee"/>
    <origin xyz="0.2 0 0" rpy="0 0 0"/>
  </joint>

  <link name="ee">
    <visual>
      <geometry><sphere radius="0.018"/></geometry>
      <material name="tip_red"/>
    </visual>
  </link>
</robot>
