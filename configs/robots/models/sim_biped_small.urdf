<?xml version="1.0"?>
<!-- sim_biped_small: the i3sa simulated biped, written by sim/urdf_writer.py (do not edit by hand).
     Leg length 0.55 m (sole to base_link, zero pose), mass 30 kg, ankle F/T sensors 0.03 m above the soles. -->
<robot name="sim_biped_small">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="4.64516129"/>
      <inertia ixx="0.0178115023" ixy="0" ixz="0" iyy="0.00989527905" iyz="0" izz="0.0205821804"/>
    </inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.127906977 0.191860465 0.0959302326"/></geometry></visual>
  </link>
  <joint name="leg_left_1_joint" type="revolute">
    <parent link="base_link"/>
    <child link="leg_left_1_link"/>
    <origin xyz="0 0.0479651163 -0.0543604651" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.8" upper="0.8" effort="49.5123781" velocity="6"/>
  </joint>
  <link name="leg_left_1_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.580645161"/>
      <inertia ixx="0.000219675195" ixy="0" ixz="0" iyy="0.000219675195" iyz="0" izz="0.000296858372"/>
    </inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><cylinder radius="0.0319767442" length="0.038372093"/></geometry></visual>
  </link>
  <joint name="leg_left_2_joint" type="revolute">
    <parent link="leg_left_1_link"/>
    <child link="leg_left_2_link"/>
    <origin xyz="0 0 -0.0479651163" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0.6" effort="49.5123781" velocity="6"/>
  </joint>
  <link name="leg_left_2_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.580645161"/>
      <inertia ixx="0.000253319144" ixy="0" ixz="0" iyy="0.000324565153" iyz="0" izz="0.000324565153"/>
    </inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.0639534884 0.0511627907 0.0511627907"/></geometry></visual>
  </link>
  <joint name="leg_left_3_joint" type="revolute">
    <parent link="leg_left_2_link"/>
    <child link="leg_left_3_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.2" upper="1" effort="49.5123781" velocity="6"/>
  </joint>
  <link name="leg_left_3_link">
    <inertial>
      <origin xyz="0 0 -0.0959302326" rpy="0 0 0"/>
      <mass value="2.12903226"/>
      <inertia ixx="0.00731459028" ixy="0" ixz="0" iyy="0.00731459028" iyz="0" izz="0.0015674122"/>
    </inertial>
    <visual><origin xyz="0 0 -0.0959302326" rpy="0 0 0"/><geometry><cylinder radius="0.038372093" length="0.191860465"/></geometry></visual>
  </link>
  <joint name="leg_left_4_joint" type="revolute">
    <parent link="leg_left_3_link"/>
    <child link="leg_left_4_link"/>
    <origin xyz="0 0 -0.191860465" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="2.6" effort="49.5123781" velocity="6"/>
  </joint>
  <link name="leg_left_4_link">
    <inertial>
      <origin xyz="0 0 -0.0959302326" rpy="0 0 0"/>
      <mass value="1.5483871"/>
      <inertia ixx="0.00514554511" ixy="0" ixz="0" iyy="0.00514554511" iyz="0" izz="0.000791622324"/>
    </inertial>
    <visual><origin xyz="0 0 -0.0959302326" rpy="0 0 0"/><geometry><cylinder radius="0.0319767442" length="0.191860465"/></geometry></visual>
  </link>
  <joint name="leg_left_5_joint" type="revolute">
    <parent link="leg_left_4_link"/>
    <child link="leg_left_5_link"/>
    <origin xyz="0 0 -0.191860465" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.3" upper="0.8" effort="49.5123781" velocity="6"/>
  </joint>
  <link name="leg_left_5_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.290322581"/>
      <inertia ixx="7.12460092e-05" ixy="0" ixz="0" iyy="7.12460092e-05" iyz="0" izz="7.12460092e-05"/>
    </inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.038372093 0.038372093 0.038372093"/></geometry></visual>
  </link>
  <joint name="leg_left_6_joint" type="revolute">
    <parent link="leg_left_5_link"/>
    <child link="leg_left_6_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0.6" effort="49.5123781" velocity="6"/>
  </joint>
  <link name="leg_left_6_link">
    <inertial>
      <origin xyz="0.00959302326 0.00639534884 -0.0479651163" rpy="0 0 0"/>
      <mass value="0.387096774"/>
      <inertia ixx="0.000291580889" ixy="0" ixz="0" iyy="0.000614826672" iyz="0" izz="0.000840439034"/>
    </inertial>
    <visual><origin xyz="0.00959302326 0.00639534884 -0.0479651163" rpy="0 0 0"/><geometry><box size="0.134302326 0.0895348837 0.0319767442"/></geometry></visual>
  </link>
  <joint name="left_sole_joint" type="fixed">
    <parent link="leg_left_6_link"/>
    <child link="left_sole_link"/>
    <origin xyz="0 0 -0.0639534884" rpy="0 0 0"/>
  </joint>
  <link name="left_sole_link"/>
  <joint name="left_ankle_ft_joint" type="fixed">
    <parent link="leg_left_6_link"/>
    <child link="left_ankle_ft_link"/>
    <origin xyz="0 0 -0.0339534884" rpy="0 0 0"/>
  </joint>
  <link name="left_ankle_ft_link"/>
  <joint name="leg_right_1_joint" type="revolute">
    <parent link="base_link"/>
    <child link="leg_right_1_link"/>
    <origin xyz="0 -0.0479651163 -0.0543604651" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.8" upper="0.8" effort="49.5123781" velocity="6"/>
  </joint>
  <link name="leg_right_1_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.580645161"/>
      <inertia ixx="0.000219675195" ixy="0" ixz="0" iyy="0.000219675195" iyz="0" izz="0.000296858372"/>
    </inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><cylinder radius="0.0319767442" length="0.038372093"/></geometry></visual>
  </link>
  <joint name="leg_right_2_joint" type="revolute">
    <parent link="leg_right_1_link"/>
    <child link="leg_right_2_link"/>
    <origin xyz="0 0 -0.0479651163" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0.6" effort="49.5123781" velocity="6"/>
  </joint>
  <link name="leg_right_2_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.580645161"/>
      <inertia ixx="0.000253319144" ixy="0" ixz="0" iyy="0.000324565153" iyz="0" izz="0.000324565153"/>
    </inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.0639534884 0.0511627907 0.0511627907"/></geometry></visual>
  </link>
  <joint name="leg_right_3_joint" type="revolute">
    <parent link="leg_right_2_link"/>
    <child link="leg_right_3_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.2" upper="1" effort="49.5123781" velocity="6"/>
  </joint>
  <link name="leg_right_3_link">
    <inertial>
      <origin xyz="0 0 -0.0959302326" rpy="0 0 0"/>
      <mass value="2.12903226"/>
      <inertia ixx="0.00731459028" ixy="0" ixz="0" iyy="0.00731459028" iyz="0" izz="0.0015674122"/>
    </inertial>
    <visual><origin xyz="0 0 -0.0959302326" rpy="0 0 0"/><geometry><cylinder radius="0.038372093" length="0.191860465"/></geometry></visual>
  </link>
  <joint name="leg_right_4_joint" type="revolute">
    <parent link="leg_right_3_link"/>
    <child link="leg_right_4_link"/>
    <origin xyz="0 0 -0.191860465" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="2.6" effort="49.5123781" velocity="6"/>
  </joint>
  <link name="leg_right_4_link">
    <inertial>
      <origin xyz="0 0 -0.0959302326" rpy="0 0 0"/>
      <mass value="1.5483871"/>
      <inertia ixx="0.00514554511" ixy="0" ixz="0" iyy="0.00514554511" iyz="0" izz="0.000791622324"/>
    </inertial>
    <visual><origin xyz="0 0 -0.0959302326" rpy="0 0 0"/><geometry><cylinder radius="0.0319767442" length="0.191860465"/></geometry></visual>
  </link>
  <joint name="leg_right_5_joint" type="revolute">
    <parent link="leg_right_4_link"/>
    <child link="leg_right_5_link"/>
    <origin xyz="0 0 -0.191860465" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.3" upper="0.8" effort="49.5123781" velocity="6"/>
  </joint>
  <link name="leg_right_5_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.290322581"/>
      <inertia ixx="7.12460092e-05" ixy="0" ixz="0" iyy="7.12460092e-05" iyz="0" izz="7.12460092e-05"/>
    </inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.038372093 0.038372093 0.038372093"/></geometry></visual>
  </link>
  <joint name="leg_right_6_joint" type="revolute">
    <parent link="leg_right_5_link"/>
    <child link="leg_right_6_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0.6" effort="49.5123781" velocity="6"/>
  </joint>
  <link name="leg_right_6_link">
    <inertial>
      <origin xyz="0.00959302326 -0.00639534884 -0.0479651163" rpy="0 0 0"/>
      <mass value="0.387096774"/>
      <inertia ixx="0.000291580889" ixy="0" ixz="0" iyy="0.000614826672" iyz="0" izz="0.000840439034"/>
    </inertial>
    <visual><origin xyz="0.00959302326 -0.00639534884 -0.0479651163" rpy="0 0 0"/><geometry><box size="0.134302326 0.0895348837 0.0319767442"/></geometry></visual>
  </link>
  <joint name="right_sole_joint" type="fixed">
    <parent link="leg_right_6_link"/>
    <child link="right_sole_link"/>
    <origin xyz="0 0 -0.0639534884" rpy="0 0 0"/>
  </joint>
  <link name="right_sole_link"/>
  <joint name="right_ankle_ft_joint" type="fixed">
    <parent link="leg_right_6_link"/>
    <child link="right_ankle_ft_link"/>
    <origin xyz="0 0 -0.0339534884" rpy="0 0 0"/>
  </joint>
  <link name="right_ankle_ft_link"/>
  <joint name="torso_1_joint" type="revolute">
    <parent link="base_link"/>
    <child link="torso_1_link"/>
    <origin xyz="0 0 0.0479651163" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.2" upper="1.2" effort="49.5123781" velocity="6"/>
  </joint>
  <link name="torso_1_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.774193548"/>
      <inertia ixx="0.000572606814" ixy="0" ixz="0" iyy="0.000572606814" iyz="0" izz="0.00101327657"/>
    </inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><cylinder radius="0.0511627907" length="0.0319767442"/></geometry></visual>
  </link>
  <joint name="torso_2_joint" type="revolute">
    <parent link="torso_1_link"/>
    <child link="torso_2_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.3" upper="0.8" effort="49.5123781" velocity="6"/>
  </joint>
  <link name="torso_2_link">
    <inertial>
      <origin xyz="0 0 0.159883721" rpy="0 0 0"/>
      <mass value="7.74193548"/>
      <inertia ixx="0.0839383538" ixy="0" ixz="0" iyy="0.0662060137" iyz="0" izz="0.0432753537"/>
    </inertial>
    <visual><origin xyz="0 0 0.159883721" rpy="0 0 0"/><geometry><box size="0.140697674 0.21744186 0.287790698"/></geometry></visual>
  </link>
  <joint name="head_1_joint" type="revolute">
    <parent link="torso_2_link"/>
    <child link="head_1_link"/>
    <origin xyz="0 0 0.319767442" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.2" upper="1.2" effort="49.5123781" velocity="6"/>
  </joint>
  <link name="head_1_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.387096774"/>
      <inertia ixx="6.86072681e-05" ixy="0" ixz="0" iyy="6.86072681e-05" iyz="0" izz="7.12460092e-05"/>
    </inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><cylinder radius="0.0191860465" length="0.0319767442"/></geometry></visual>
  </link>
  <joint name="head_2_joint" type="revolute">
    <parent link="head_1_link"/>
    <child link="head_2_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.3" upper="0.8" effort="49.5123781" velocity="6"/>
  </joint>
  <link name="head_2_link">
    <inertial>
      <origin xyz="0 0 0.076744186" rpy="0 0 0"/>
      <mass value="1.16129032"/>
      <inertia ixx="0.00189989358" ixy="0" ixz="0" iyy="0.00189989358" iyz="0" izz="0.00189989358"/>
    </inertial>
    <visual><origin xyz="0 0 0.076744186" rpy="0 0 0"/><geometry><sphere radius="0.0639534884"/></geometry></visual>
  </link>
  <joint name="arm_left_1_joint" type="revolute">
    <parent link="torso_2_link"/>
    <child link="arm_left_1_link"/>
    <origin xyz="0 0.140697674 0.255813953" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3" upper="1.5" effort="49.5123781" velocity="6"/>
  </joint>
  <link name="arm_left_1_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.193548387"/>
      <inertia ixx="7.91622324e-05" ixy="0" ixz="0" iyy="7.91622324e-05" iyz="0" izz="7.91622324e-05"/>
    </inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.0319767442"/></geometry></visual>
  </link>
  <joint name="arm_left_2_joint" type="revolute">
    <parent link="arm_left_1_link"/>
    <child link="arm_left_2_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.5" upper="1.5" effort="49.5123781" velocity="6"/>
  </joint>
  <link name="arm_left_2_link">
    <inertial>
      <origin xyz="0 0 -0.0895348837" rpy="0 0 0"/>
      <mass value="0.967741935"/>
      <inertia ixx="0.00278634566" ixy="0" ixz="0" iyy="0.00278634566" iyz="0" izz="0.000400758802"/>
    </inertial>
    <visual><origin xyz="0 0 -0.0895348837" rpy="0 0 0"/><geometry><cylinder radius="0.0287790698" length="0.179069767"/></geometry></visual>
  </link>
  <joint name="arm_left_3_joint" type="revolute">
    <parent link="arm_left_2_link"/>
    <child link="arm_left_3_link"/>
    <origin xyz="0 0 -0.179069767" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.4" upper="0" effort="49.5123781" velocity="6"/>
  </joint>
  <link name="arm_left_3_link">
    <inertial>
      <origin xyz="0 0 -0.0831395349" rpy="0 0 0"/>
      <mass value="0.967741935"/>
      <inertia ixx="0.00238806068" ixy="0" ixz="0" iyy="0.00238806068" iyz="0" izz="0.00031664893"/>
    </inertial>
    <visual><origin xyz="0 0 -0.0831395349" rpy="0 0 0"/><geometry><cylinder radius="0.0255813953" length="0.16627907"/></geometry></visual>
  </link>
  <joint name="arm_right_1_joint" type="revolute">
    <parent link="torso_2_link"/>
    <child link="arm_right_1_link"/>
    <origin xyz="0 -0.140697674 0.255813953" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3" upper="1.5" effort="49.5123781" velocity="6"/>
  </joint>
  <link name="arm_right_1_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.193548387"/>
      <inertia ixx="7.91622324e-05" ixy="0" ixz="0" iyy="7.91622324e-05" iyz="0" izz="7.91622324e-05"/>
    </inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.0319767442"/></geometry></visual>
  </link>
  <joint name="arm_right_2_joint" type="revolute">
    <parent link="arm_right_1_link"/>
    <child link="arm_right_2_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.5" upper="1.5" effort="49.5123781" velocity="6"/>
  </joint>
  <link name="arm_right_2_link">
    <inertial>
      <origin xyz="0 0 -0.0895348837" rpy="0 0 0"/>
      <mass value="0.967741935"/>
      <inertia ixx="0.00278634566" ixy="0" ixz="0" iyy="0.00278634566" iyz="0" izz="0.000400758802"/>
    </inertial>
    <visual><origin xyz="0 0 -0.0895348837" rpy="0 0 0"/><geometry><cylinder radius="0.0287790698" length="0.179069767"/></geometry></visual>
  </link>
  <joint name="arm_right_3_joint" type="revolute">
    <parent link="arm_right_2_link"/>
    <child link="arm_right_3_link"/>
    <origin xyz="0 0 -0.179069767" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.4" upper="0" effort="49.5123781" velocity="6"/>
  </joint>
  <link name="arm_right_3_link">
    <inertial>
      <origin xyz="0 0 -0.0831395349" rpy="0 0 0"/>
      <mass value="0.967741935"/>
      <inertia ixx="0.00238806068" ixy="0" ixz="0" iyy="0.00238806068" iyz="0" izz="0.00031664893"/>
    </inertial>
    <visual><origin xyz="0 0 -0.0831395349" rpy="0 0 0"/><geometry><cylinder radius="0.0255813953" length="0.16627907"/></geometry></visual>
  </link>
</robot>
