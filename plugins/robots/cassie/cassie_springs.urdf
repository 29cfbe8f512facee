<?xml version="1.0"?>
<!-- romopt's springy Cassie: cassie.urdf with the leaf-spring joints free. Inertial and kinematic
     data only (no visuals, no collisions). The knee springs (knee_joint_*: shin relative to knee)
     and heel springs (ankle_spring_joint_*: heel spring relative to tarsus) are revolute about
     their z axes; their stiffness is in cassie_springs.spec.json (URDF has no spring
     element). Limits: knee -0.1 .. 0.075 rad, heel -0.1 .. 0.1 rad; damping 0.1 N·m·s/rad.
     23 links, 33.0052 kg.
     Numbers from the fixed-spring Cassie model of Agility Robotics / DAIRLab (BSD-3). -->
<robot name="cassie">
  <link name="pelvis">
    <inertial>
      <origin xyz="0.05066 0.000346 0.02841" rpy="0 0 0"/>
      <mass value="10.33"/>
      <inertia ixx="0.094158" ixy="0.0001685" ixz="0.015026" iyy="0.084066" iyz="0.0005156" izz="0.11277"/>
    </inertial>
  </link>

  <!-- left leg -->
  <link name="yaw_left">
    <inertial>
      <origin xyz="0.0257 0.0001 0.0179" rpy="0 -1.570796 0"/>
      <mass value="1.82"/>
      <inertia ixx="0.002722" ixy="0.000000703" ixz="0.00000153" iyy="0.005586" iyz="0.00000261" izz="0.004638"/>
    </inertial>
  </link>
  <link name="hip_left">
    <inertial>
      <origin xyz="-0.05572 0 0.00001" rpy="-1.570796 1.570796 0"/>
      <mass value="1.171"/>
      <inertia ixx="0.000842" ixy="0.0000002462" ixz="-0.0000006251" iyy="0.006076" iyz="-0.00000004" izz="0.006436"/>
    </inertial>
  </link>
  <link name="thigh_left">
    <inertial>
      <origin xyz="0.05946 0.00005 -0.03581" rpy="0 0 0"/>
      <mass value="5.52"/>
      <inertia ixx="0.017969" ixy="0.0002836" ixz="-0.011685" iyy="0.056284" iyz="-0.00001926" izz="0.049756"/>
    </inertial>
  </link>
  <link name="knee_left">
    <inertial>
      <origin xyz="0.023 0.03207 -0.002181" rpy="0 0 0"/>
      <mass value="0.7578"/>
      <inertia ixx="0.002159" ixy="0.0009564" ixz="0.000002837" iyy="0.001438" iyz="0.000000739" izz="0.003344"/>
    </inertial>
  </link>
  <link name="shin_left">
    <inertial>
      <origin xyz="0.18338 0.001169 0.0002123" rpy="0 0 0"/>
      <mass value="0.5771"/>
      <inertia ixx="0.0003602" ixy="0.0003335" ixz="-0.0000001941" iyy="0.034132" iyz="0.0000002652" izz="0.034111"/>
    </inertial>
  </link>
  <link name="knee_spring_left">
    <inertial>
      <origin xyz="0.08364 0.003427 0" rpy="0 0 0"/>
      <mass value="0.1864"/>
      <inertia ixx="0.0000543" ixy="0.00004601" ixz="0" iyy="0.001712" iyz="0" izz="0.001669"/>
    </inertial>
  </link>
  <link name="tarsus_left">
    <inertial>
      <origin xyz="0.11046 -0.03058 -0.00131" rpy="0 0 0"/>
      <mass value="0.782"/>
      <inertia ixx="0.001125" ixy="-0.002878" ixz="-0.00006329" iyy="0.023138" iyz="0.00003615" izz="0.023947"/>
    </inertial>
  </link>
  <link name="heel_spring_left">
    <inertial>
      <origin xyz="0.08097 0.00223 -0.0000385" rpy="0 0 0"/>
      <mass value="0.1259"/>
      <inertia ixx="0.00003016" ixy="0.00001528" ixz="0.000000575" iyy="0.001049" iyz="-0.0000000557" izz="0.001028"/>
    </inertial>
  </link>
  <link name="toe_left">
    <inertial>
      <origin xyz="0.00474 0.02748 -0.00014" rpy="0 0 0"/>
      <mass value="0.1498"/>
      <inertia ixx="0.000287" ixy="-0.00009863" ixz="-0.000001456" iyy="0.0001713" iyz="0.0000001716" izz="0.0004491"/>
    </inertial>
  </link>
  <!-- foot crank and plantar rod, lumped as point masses at the heel of the toe -->
  <link name="foot_crank_mass_left">
    <inertial>
      <mass value="0.129"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
  <link name="plantar_rod_mass_left">
    <inertial>
      <mass value="0.1186"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>

  <!-- right leg -->
  <link name="yaw_right">
    <inertial>
      <origin xyz="0.0257 -0.0001 0.0179" rpy="0 -1.570796 0"/>
      <mass value="1.82"/>
      <inertia ixx="0.002722" ixy="-0.000000703" ixz="0.00000153" iyy="0.005586" iyz="-0.00000261" izz="0.004638"/>
    </inertial>
  </link>
  <link name="hip_right">
    <inertial>
      <origin xyz="-0.05572 0 -0.00001" rpy="-1.570796 1.570796 0"/>
      <mass value="1.171"/>
      <inertia ixx="0.000842" ixy="0.0000002462" ixz="0.0000006251" iyy="0.006076" iyz="0.00000004" izz="0.006436"/>
    </inertial>
  </link>
  <link name="thigh_right">
    <inertial>
      <origin xyz="0.05946 0.00005 0.03581" rpy="0 0 0"/>
      <mass value="5.52"/>
      <inertia ixx="0.017969" ixy="0.0002836" ixz="0.011685" iyy="0.056284" iyz="0.00001926" izz="0.049756"/>
    </inertial>
  </link>
  <link name="knee_right">
    <inertial>
      <origin xyz="0.023 0.03207 0.002181" rpy="0 0 0"/>
      <mass value="0.7578"/>
      <inertia ixx="0.002159" ixy="0.0009564" ixz="0.000002837" iyy="0.001438" iyz="-0.000000739" izz="0.003344"/>
    </inertial>
  </link>
  <link name="shin_right">
    <inertial>
      <origin xyz="0.18338 0.001169 -0.0002123" rpy="0 0 0"/>
      <mass value="0.5771"/>
      <inertia ixx="0.0003602" ixy="0.000334" ixz="0.0000001941" iyy="0.034132" iyz="-0.0000002652" izz="0.034111"/>
    </inertial>
  </link>
  <link name="knee_spring_right">
    <inertial>
      <origin xyz="0.08364 0.003427 0" rpy="0 0 0"/>
      <mass value="0.1864"/>
      <inertia ixx="0.0000543" ixy="0.00004601" ixz="0" iyy="0.001712" iyz="0" izz="0.001669"/>
    </inertial>
  </link>
  <link name="tarsus_right">
    <inertial>
      <origin xyz="0.11046 -0.03058 -0.00131" rpy="0 0 0"/>
      <mass value="0.782"/>
      <inertia ixx="0.001125" ixy="-0.002878" ixz="0.00006329" iyy="0.023138" iyz="-0.00003615" izz="0.023947"/>
    </inertial>
  </link>
  <link name="heel_spring_right">
    <inertial>
      <origin xyz="0.08097 0.00223 -0.0000385" rpy="0 0 0"/>
      <mass value="0.1259"/>
      <inertia ixx="0.00003016" ixy="0.00001528" ixz="0.000000575" iyy="0.001049" iyz="-0.0000000557" izz="0.001028"/>
    </inertial>
  </link>
  <link name="toe_right">
    <inertial>
      <origin xyz="0.00474 0.02748 0.00014" rpy="0 0 0"/>
      <mass value="0.1498"/>
      <inertia ixx="0.000287" ixy="-0.00009863" ixz="0.000001456" iyy="0.0001713" iyz="-0.0000001716" izz="0.0004491"/>
    </inertial>
  </link>
  <link name="foot_crank_mass_right">
    <inertial>
      <mass value="0.129"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
  <link name="plantar_rod_mass_right">
    <inertial>
      <mass value="0.1186"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>

  <!-- left leg joints (all axes are the local z axis) -->
  <joint name="hip_roll_left" type="revolute">
    <parent link="pelvis"/>
    <child link="yaw_left"/>
    <origin xyz="0.021 0.135 0" rpy="0 1.570796 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.262" upper="0.393" effort="300" velocity="1000"/>
    <dynamics damping="1"/>
  </joint>
  <joint name="hip_yaw_left" type="revolute">
    <parent link="yaw_left"/>
    <child link="hip_left"/>
    <origin xyz="0 0 -0.07" rpy="0 -1.570796 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.393" upper="0.393" effort="300" velocity="1000"/>
    <dynamics damping="1"/>
  </joint>
  <joint name="hip_pitch_left" type="revolute">
    <parent link="hip_left"/>
    <child link="thigh_left"/>
    <origin xyz="0 0 -0.09" rpy="1.570796 1.570796 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.873" upper="1.396" effort="300" velocity="1000"/>
    <dynamics damping="1"/>
  </joint>
  <joint name="knee_left" type="revolute">
    <parent link="thigh_left"/>
    <child link="knee_left"/>
    <origin xyz="0.12 0 0.0045" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.862" upper="-0.646" effort="300" velocity="1000"/>
    <dynamics damping="1"/>
  </joint>
  <joint name="knee_joint_left" type="revolute">
    <parent link="knee_left"/>
    <child link="shin_left"/>
    <origin xyz="0.06068 0.04741 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.1" upper="0.075" effort="0" velocity="1000"/>
    <dynamics damping="0.1"/>
  </joint>
  <joint name="knee_spring_left_fixed" type="fixed">
    <parent link="knee_left"/>
    <child link="knee_spring_left"/>
    <origin xyz="0.06068 0.08241 0" rpy="0 0 0"/>
  </joint>
  <joint name="ankle_joint_left" type="revolute">
    <parent link="shin_left"/>
    <child link="tarsus_left"/>
    <origin xyz="0.43476 0.02 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.8" upper="3" effort="0" velocity="1000"/>
    <dynamics damping="0.1"/>
  </joint>
  <joint name="ankle_spring_joint_left" type="revolute">
    <parent link="tarsus_left"/>
    <child link="heel_spring_left"/>
    <origin xyz="-0.01269 -0.03059 0.00092" rpy="0.078 0.00549 2.7192"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.1" upper="0.1" effort="0" velocity="1000"/>
    <dynamics damping="0.1"/>
  </joint>
  <joint name="toe_left" type="revolute">
    <parent link="tarsus_left"/>
    <child link="toe_left"/>
    <origin xyz="0.408 -0.04 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8" upper="0" effort="300" velocity="1000"/>
    <dynamics damping="1"/>
  </joint>
  <joint name="foot_crank_mass_left" type="fixed">
    <parent link="toe_left"/>
    <child link="foot_crank_mass_left"/>
    <origin xyz="0.055 0 0.00776" rpy="0 0 0"/>
  </joint>
  <joint name="plantar_rod_mass_left" type="fixed">
    <parent link="toe_left"/>
    <child link="plantar_rod_mass_left"/>
    <origin xyz="0.055 0 0.00776" rpy="0 0 0"/>
  </joint>

  <!-- right leg joints -->
  <joint name="hip_roll_right" type="revolute">
    <parent link="pelvis"/>
    <child link="yaw_right"/>
    <origin xyz="0.021 -0.135 0" rpy="0 1.570796 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.393" upper="0.262" effort="300" velocity="1000"/>
    <dynamics damping="1"/>
  </joint>
  <joint name="hip_yaw_right" type="revolute">
    <parent link="yaw_right"/>
    <child link="hip_right"/>
    <origin xyz="0 0 -0.07" rpy="0 -1.570796 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.393" upper="0.393" effort="300" velocity="1000"/>
    <dynamics damping="1"/>
  </joint>
  <joint name="hip_pitch_right" type="revolute">
    <parent link="hip_right"/>
    <child link="thigh_right"/>
    <origin xyz="0 0 -0.09" rpy="1.570796 1.570796 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.873" upper="1.396" effort="300" velocity="1000"/>
    <dynamics damping="1"/>
  </joint>
  <joint name="knee_right" type="revolute">
    <parent link="thigh_right"/>
    <child link="knee_right"/>
    <origin xyz="0.12 0 -0.0045" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.862" upper="-0.646" effort="300" velocity="1000"/>
    <dynamics damping="1"/>
  </joint>
  <joint name="knee_joint_right" type="revolute">
    <parent link="knee_right"/>
    <child link="shin_right"/>
    <origin xyz="0.06068 0.04741 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.1" upper="0.075" effort="0" velocity="1000"/>
    <dynamics damping="0.1"/>
  </joint>
  <joint name="knee_spring_right_fixed" type="fixed">
    <parent link="knee_right"/>
    <child link="knee_spring_right"/>
    <origin xyz="0.06068 0.08241 0" rpy="0 0 0"/>
  </joint>
  <joint name="ankle_joint_right" type="revolute">
    <parent link="shin_right"/>
    <child link="tarsus_right"/>
    <origin xyz="0.43476 0.02 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.8" upper="3" effort="0" velocity="1000"/>
    <dynamics damping="0.1"/>
  </joint>
  <joint name="ankle_spring_joint_right" type="revolute">
    <parent link="tarsus_right"/>
    <child link="heel_spring_right"/>
    <origin xyz="-0.01269 -0.03059 -0.00092" rpy="-0.078 -0.00549 2.7192"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.1" upper="0.1" effort="0" velocity="1000"/>
    <dynamics damping="0.1"/>
  </joint>
  <joint name="toe_right" type="revolute">
    <parent link="tarsus_right"/>
    <child link="toe_right"/>
    <origin xyz="0.408 -0.04 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8" upper="0" effort="300" velocity="1000"/>
    <dynamics damping="1"/>
  </joint>
  <joint name="foot_crank_mass_right" type="fixed">
    <parent link="toe_right"/>
    <child link="foot_crank_mass_right"/>
    <origin xyz="0.055 0 -0.00776" rpy="0 0 0"/>
  </joint>
  <joint name="plantar_rod_mass_right" type="fixed">
    <parent link="toe_right"/>
    <child link="plantar_rod_mass_right"/>
    <origin xyz="0.055 0 -0.00776" rpy="0 0 0"/>
  </joint>
</robot>
