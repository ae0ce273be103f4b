<?xml version="1.0"?>
<!-- sim_biped: the i3sa simulated biped, written by sim/urdf_writer.py (do not edit by hand).
     Leg length 0.86 m (sole to base_link, zero pose), mass 77.5 kg, ankle F/T sensors 0.04 m above the soles. -->
<robot name="sim_biped">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="12"/>
      <inertia ixx="0.1125" ixy="0" ixz="0" iyy="0.0625" iyz="0" izz="0.13"/>
    </inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.2 0.3 0.15"/></geometry></visual>
  </link>
  <joint name="leg_left_1_joint" type="revolute">
    <parent link="base_link"/>
    <child link="leg_left_1_link"/>
    <origin xyz="0 0.075 -0.085" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.8" upper="0.8" effort="200" velocity="6"/>
  </joint>
  <link name="leg_left_1_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.0013875" ixy="0" ixz="0" iyy="0.0013875" iyz="0" izz="0.001875"/>
    </inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><cylinder radius="0.05" length="0.06"/></geometry></visual>
  </link>
  <joint name="leg_left_2_joint" type="revolute">
    <parent link="leg_left_1_link"/>
    <child link="leg_left_2_link"/>
    <origin xyz="0 0 -0.075" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0.6" effort="200" velocity="6"/>
  </joint>
  <link name="leg_left_2_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.0016" ixy="0" ixz="0" iyy="0.00205" iyz="0" izz="0.00205"/>
    </inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.1 0.08 0.08"/></geometry></visual>
  </link>
  <joint name="leg_left_3_joint" type="revolute">
    <parent link="leg_left_2_link"/>
    <child link="leg_left_3_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.2" upper="1" effort="200" velocity="6"/>
  </joint>
  <link name="leg_left_3_link">
    <inertial>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <mass value="5.5"/>
      <inertia ixx="0.0462" ixy="0" ixz="0" iyy="0.0462" iyz="0" izz="0.0099"/>
    </inertial>
    <visual><origin xyz="0 0 -0.15" rpy="0 0 0"/><geometry><cylinder radius="0.06" length="0.3"/></geometry></visual>
  </link>
  <joint name="leg_left_4_joint" type="revolute">
    <parent link="leg_left_3_link"/>
    <child link="leg_left_4_link"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="2.6" effort="200" velocity="6"/>
  </joint>
  <link name="leg_left_4_link">
    <inertial>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <mass value="4"/>
      <inertia ixx="0.0325" ixy="0" ixz="0" iyy="0.0325" iyz="0" izz="0.005"/>
    </inertial>
    <visual><origin xyz="0 0 -0.15" rpy="0 0 0"/><geometry><cylinder radius="0.05" length="0.3"/></geometry></visual>
  </link>
  <joint name="leg_left_5_joint" type="revolute">
    <parent link="leg_left_4_link"/>
    <child link="leg_left_5_link"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.3" upper="0.8" effort="200" velocity="6"/>
  </joint>
  <link name="leg_left_5_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.75"/>
      <inertia ixx="0.00045" ixy="0" ixz="0" iyy="0.00045" iyz="0" izz="0.00045"/>
    </inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.06 0.06 0.06"/></geometry></visual>
  </link>
  <joint name="leg_left_6_joint" type="revolute">
    <parent link="leg_left_5_link"/>
    <child link="leg_left_6_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0.6" effort="200" velocity="6"/>
  </joint>
  <link name="leg_left_6_link">
    <inertial>
      <origin xyz="0.015 0.01 -0.075" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.00184166667" ixy="0" ixz="0" iyy="0.00388333333" iyz="0" izz="0.00530833333"/>
    </inertial>
    <visual><origin xyz="0.015 0.01 -0.075" rpy="0 0 0"/><geometry><box size="0.21 0.14 0.05"/></geometry></visual>
  </link>
  <joint name="left_sole_joint" type="fixed">
    <parent link="leg_left_6_link"/>
    <child link="left_sole_link"/>
    <origin xyz="0 0 -0.1" rpy="0 0 0"/>
  </joint>
  <link name="left_sole_link"/>
  <joint name="left_ankle_ft_joint" type="fixed">
    <parent link="leg_left_6_link"/>
    <child link="left_ankle_ft_link"/>
    <origin xyz="0 0 -0.06" rpy="0 0 0"/>
  </joint>
  <link name="left_ankle_ft_link"/>
  <joint name="leg_right_1_joint" type="revolute">
    <parent link="base_link"/>
    <child link="leg_right_1_link"/>
    <origin xyz="0 -0.075 -0.085" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.8" upper="0.8" effort="200" velocity="6"/>
  </joint>
  <link name="leg_right_1_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.0013875" ixy="0" ixz="0" iyy="0.0013875" iyz="0" izz="0.001875"/>
    </inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><cylinder radius="0.05" length="0.06"/></geometry></visual>
  </link>
  <joint name="leg_right_2_joint" type="revolute">
    <parent link="leg_right_1_link"/>
    <child link="leg_right_2_link"/>
    <origin xyz="0 0 -0.075" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0.6" effort="200" velocity="6"/>
  </joint>
  <link name="leg_right_2_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.0016" ixy="0" ixz="0" iyy="0.00205" iyz="0" izz="0.00205"/>
    </inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.1 0.08 0.08"/></geometry></visual>
  </link>
  <joint name="leg_right_3_joint" type="revolute">
    <parent link="leg_right_2_link"/>
    <child link="leg_right_3_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.2" upper="1" effort="200" velocity="6"/>
  </joint>
  <link name="leg_right_3_link">
    <inertial>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <mass value="5.5"/>
      <inertia ixx="0.0462" ixy="0" ixz="0" iyy="0.0462" iyz="0" izz="0.0099"/>
    </inertial>
    <visual><origin xyz="0 0 -0.15" rpy="0 0 0"/><geometry><cylinder radius="0.06" length="0.3"/></geometry></visual>
  </link>
  <joint name="leg_right_4_joint" type="revolute">
    <parent link="leg_right_3_link"/>
    <child link="leg_right_4_link"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="2.6" effort="200" velocity="6"/>
  </joint>
  <link name="leg_right_4_link">
    <inertial>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <mass value="4"/>
      <inertia ixx="0.0325" ixy="0" ixz="0" iyy="0.0325" iyz="0" izz="0.005"/>
    </inertial>
    <visual><origin xyz="0 0 -0.15" rpy="0 0 0"/><geometry><cylinder radius="0.05" length="0.3"/></geometry></visual>
  </link>
  <joint name="leg_right_5_joint" type="revolute">
    <parent link="leg_right_4_link"/>
    <child link="leg_right_5_link"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.3" upper="0.8" effort="200" velocity="6"/>
  </joint>
  <link name="leg_right_5_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.75"/>
      <inertia ixx="0.00045" ixy="0" ixz="0" iyy="0.00045" iyz="0" izz="0.00045"/>
    </inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.06 0.06 0.06"/></geometry></visual>
  </link>
  <joint name="leg_right_6_joint" type="revolute">
    <parent link="leg_right_5_link"/>
    <child link="leg_right_6_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0.6" effort="200" velocity="6"/>
  </joint>
  <link name="leg_right_6_link">
    <inertial>
      <origin xyz="0.015 -0.01 -0.075" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.00184166667" ixy="0" ixz="0" iyy="0.00388333333" iyz="0" izz="0.00530833333"/>
    </inertial>
    <visual><origin xyz="0.015 -0.01 -0.075" rpy="0 0 0"/><geometry><box size="0.21 0.14 0.05"/></geometry></visual>
  </link>
  <joint name="right_sole_joint" type="fixed">
    <parent link="leg_right_6_link"/>
    <child link="right_sole_link"/>
    <origin xyz="0 0 -0.1" rpy="0 0 0"/>
  </joint>
  <link name="right_sole_link"/>
  <joint name="right_ankle_ft_joint" type="fixed">
    <parent link="leg_right_6_link"/>
    <child link="right_ankle_ft_link"/>
    <origin xyz="0 0 -0.06" rpy="0 0 0"/>
  </joint>
  <link name="right_ankle_ft_link"/>
  <joint name="torso_1_joint" type="revolute">
    <parent link="base_link"/>
    <child link="torso_1_link"/>
    <origin xyz="0 0 0.075" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.2" upper="1.2" effort="200" velocity="6"/>
  </joint>
  <link name="torso_1_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="2"/>
      <inertia ixx="0.00361666667" ixy="0" ixz="0" iyy="0.00361666667" iyz="0" izz="0.0064"/>
    </inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><cylinder radius="0.08" length="0.05"/></geometry></visual>
  </link>
  <joint name="torso_2_joint" type="revolute">
    <parent link="torso_1_link"/>
    <child link="torso_2_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.3" upper="0.8" effort="200" velocity="6"/>
  </joint>
  <link name="torso_2_link">
    <inertial>
      <origin xyz="0 0 0.25" rpy="0 0 0"/>
      <mass value="20"/>
      <inertia ixx="0.530166667" ixy="0" ixz="0" iyy="0.418166667" iyz="0" izz="0.273333333"/>
    </inertial>
    <visual><origin xyz="0 0 0.25" rpy="0 0 0"/><geometry><box size="0.22 0.34 0.45"/></geometry></visual>
  </link>
  <joint name="head_1_joint" type="revolute">
    <parent link="torso_2_link"/>
    <child link="head_1_link"/>
    <origin xyz="0 0 0.5" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.2" upper="1.2" effort="200" velocity="6"/>
  </joint>
  <link name="head_1_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.000433333333" ixy="0" ixz="0" iyy="0.000433333333" iyz="0" izz="0.00045"/>
    </inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><cylinder radius="0.03" length="0.05"/></geometry></visual>
  </link>
  <joint name="head_2_joint" type="revolute">
    <parent link="head_1_link"/>
    <child link="head_2_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.3" upper="0.8" effort="200" velocity="6"/>
  </joint>
  <link name="head_2_link">
    <inertial>
      <origin xyz="0 0 0.12" rpy="0 0 0"/>
      <mass value="3"/>
      <inertia ixx="0.012" ixy="0" ixz="0" iyy="0.012" iyz="0" izz="0.012"/>
    </inertial>
    <visual><origin xyz="0 0 0.12" rpy="0 0 0"/><geometry><sphere radius="0.1"/></geometry></visual>
  </link>
  <joint name="arm_left_1_joint" type="revolute">
    <parent link="torso_2_link"/>
    <child link="arm_left_1_link"/>
    <origin xyz="0 0.22 0.4" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3" upper="1.5" effort="200" velocity="6"/>
  </joint>
  <link name="arm_left_1_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.0005" ixy="0" ixz="0" iyy="0.0005" iyz="0" izz="0.0005"/>
    </inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.05"/></geometry></visual>
  </link>
  <joint name="arm_left_2_joint" type="revolute">
    <parent link="arm_left_1_link"/>
    <child link="arm_left_2_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.5" upper="1.5" effort="200" velocity="6"/>
  </joint>
  <link name="arm_left_2_link">
    <inertial>
      <origin xyz="0 0 -0.14" rpy="0 0 0"/>
      <mass value="2.5"/>
      <inertia ixx="0.0175989583" ixy="0" ixz="0" iyy="0.0175989583" iyz="0" izz="0.00253125"/>
    </inertial>
    <visual><origin xyz="0 0 -0.14" rpy="0 0 0"/><geometry><cylinder radius="0.045" length="0.28"/></geometry></visual>
  </link>
  <joint name="arm_left_3_joint" type="revolute">
    <parent link="arm_left_2_link"/>
    <child link="arm_left_3_link"/>
    <origin xyz="0 0 -0.28" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.4" upper="0" effort="200" velocity="6"/>
  </joint>
  <link name="arm_left_3_link">
    <inertial>
      <origin xyz="0 0 -0.13" rpy="0 0 0"/>
      <mass value="2.5"/>
      <inertia ixx="0.0150833333" ixy="0" ixz="0" iyy="0.0150833333" iyz="0" izz="0.002"/>
    </inertial>
    <visual><origin xyz="0 0 -0.13" rpy="0 0 0"/><geometry><cylinder radius="0.04" length="0.26"/></geometry></visual>
  </link>
  <joint name="arm_right_1_joint" type="revolute">
    <parent link="torso_2_link"/>
    <child link="arm_right_1_link"/>
    <origin xyz="0 -0.22 0.4" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3" upper="1.5" effort="200" velocity="6"/>
  </joint>
  <link name="arm_right_1_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.0005" ixy="0" ixz="0" iyy="0.0005" iyz="0" izz="0.0005"/>
    </inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.05"/></geometry></visual>
  </link>
  <joint name="arm_right_2_joint" type="revolute">
    <parent link="arm_right_1_link"/>
    <child link="arm_right_2_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.5" upper="1.5" effort="200" velocity="6"/>
  </joint>
  <link name="arm_right_2_link">
    <inertial>
      <origin xyz="0 0 -0.14" rpy="0 0 0"/>
      <mass value="2.5"/>
      <inertia ixx="0.0175989583" ixy="0" ixz="0" iyy="0.0175989583" iyz="0" izz="0.00253125"/>
    </inertial>
    <visual><origin xyz="0 0 -0.14" rpy="0 0 0"/><geometry><cylinder radius="0.045" length="0.28"/></geometry></visual>
  </link>
  <joint name="arm_right_3_joint" type="revolute">
    <parent link="arm_right_2_link"/>
    <child link="arm_right_3_link"/>
    <origin xyz="0 0 -0.28" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.4" upper="0" effort="200" velocity="6"/>
  </joint>
  <link name="arm_right_3_link">
    <inertial>
      <origin xyz="0 0 -0.13" rpy="0 0 0"/>
      <mass value="2.5"/>
      <inertia ixx="0.0150833333" ixy="0" ixz="0" iyy="0.0150833333" iyz="0" izz="0.002"/>
    </inertial>
    <visual><origin xyz="0 0 -0.13" rpy="0 0 0"/><geometry><cylinder radius="0.04" length="0.26"/></geometry></visual>
  </link>
</robot>
