<?xml version="1.0"?>
<robot name="mecanum_5dof">
  <material name="platform_grey"><color rgba="0.55 0.57 0.6 1"/></material>
  <material name="wheel_black"><color rgba="0.1 0.1 0.1 1"/></material>
  <material name="arm_orange"><color rgba="0.95 0.5 0.1 1"/></material>
  <material name="arm_blue"><color rgba="0.15 0.4 0.8 1"/></material>
  <material name="tool_red"><color rgba="0.85 0.1 0.1 1"/></material>
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <mass value="20"/>
      <inertia ixx="0.2573333333" ixy="0" ixz="0" iyy="0.5773333333" iyz="0" izz="0.8013333333"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <geometry><box size="0.58 0.38 0.1"/></geometry>
      <material name="platform_grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <geometry><box size="0.58 0.38 0.1"/></geometry>
    </collision>
  </link>
  <link name="wheel_front_left_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.4"/>
      <inertia ixx="0.001081354167" ixy="0" ixz="0" iyy="0.001579375" iyz="0" izz="0.001081354167"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.0475" length="0.05"/></geometry>
      <material name="wheel_black"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.0475" length="0.05"/></geometry>
    </collision>
  </link>
  <joint name="wheel_front_left_joint" type="continuous">
    <parent link="base_link"/>
    <child link="wheel_front_left_link"/>
    <origin xyz="0.228 0.158 0.0475" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0.05" friction="0"/>
    <limit effort="100" velocity="50"/>
  </joint>
  <link name="wheel_front_right_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.4"/>
      <inertia ixx="0.001081354167" ixy="0" ixz="0" iyy="0.001579375" iyz="0" izz="0.001081354167"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.0475" length="0.05"/></geometry>
      <material name="wheel_black"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.0475" length="0.05"/></geometry>
    </collision>
  </link>
  <joint name="wheel_front_right_joint" type="continuous">
    <parent link="base_link"/>
    <child link="wheel_front_right_link"/>
    <origin xyz="0.228 -0.158 0.0475" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0.05" friction="0"/>
    <limit effort="100" velocity="50"/>
  </joint>
  <link name="wheel_rear_left_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.4"/>
      <inertia ixx="0.001081354167" ixy="0" ixz="0" iyy="0.001579375" iyz="0" izz="0.001081354167"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.0475" length="0.05"/></geometry>
      <material name="wheel_black"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.0475" length="0.05"/></geometry>
    </collision>
  </link>
  <joint name="wheel_rear_left_joint" type="continuous">
    <parent link="base_link"/>
    <child link="wheel_rear_left_link"/>
    <origin xyz="-0.228 0.158 0.0475" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0.05" friction="0"/>
    <limit effort="100" velocity="50"/>
  </joint>
  <link name="wheel_rear_right_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.4"/>
      <inertia ixx="0.001081354167" ixy="0" ixz="0" iyy="0.001579375" iyz="0" izz="0.001081354167"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.0475" length="0.05"/></geometry>
      <material name="wheel_black"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.0475" length="0.05"/></geometry>
    </collision>
  </link>
  <joint name="wheel_rear_right_joint" type="continuous">
    <parent link="base_link"/>
    <child link="wheel_rear_right_link"/>
    <origin xyz="-0.228 -0.158 0.0475" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0.05" friction="0"/>
    <limit effort="100" velocity="50"/>
  </joint>
  <link name="arm_link1">
    <inertial>
      <origin xyz="0 0 0.0735" rpy="0 0 0"/>
      <mass value="1.39"/>
      <inertia ixx="0.0028157925" ixy="0" ixz="0" iyy="0.0028157925" iyz="0" izz="0.0006255"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.0735" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.147"/></geometry>
      <material name="arm_orange"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.0735" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.147"/></geometry>
    </collision>
  </link>
  <joint name="arm_joint1" type="revolute">
    <parent link="base_link"/>
    <child link="arm_link1"/>
    <origin xyz="0.143 0 0.15000000000000002" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <dynamics damping="0.1" friction="0"/>
    <limit lower="-2.9" upper="2.9" effort="20" velocity="3"/>
  </joint>
  <link name="arm_link2">
    <inertial>
      <origin xyz="0 0 0.0775" rpy="0 0 0"/>
      <mass value="1.32"/>
      <inertia ixx="0.00293975" ixy="0" ixz="0" iyy="0.00293975" iyz="0" izz="0.000594"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.0775" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.155"/></geometry>
      <material name="arm_blue"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.0775" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.155"/></geometry>
    </collision>
  </link>
  <joint name="arm_joint2" type="revolute">
    <parent link="arm_link1"/>
    <child link="arm_link2"/>
    <origin xyz="0 0 0.147" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0.1" friction="0"/>
    <limit lower="-2.9" upper="2.9" effort="20" velocity="3"/>
  </joint>
  <link name="arm_link3">
    <inertial>
      <origin xyz="0 0 0.0675" rpy="0 0 0"/>
      <mass value="0.82"/>
      <inertia ixx="0.001429875" ixy="0" ixz="0" iyy="0.001429875" iyz="0" izz="0.000369"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.0675" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.135"/></geometry>
      <material name="arm_orange"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.0675" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.135"/></geometry>
    </collision>
  </link>
  <joint name="arm_joint3" type="revolute">
    <parent link="arm_link2"/>
    <child link="arm_link3"/>
    <origin xyz="0 0 0.155" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0.1" friction="0"/>
    <limit lower="-2.9" upper="2.9" effort="20" velocity="3"/>
  </joint>
  <link name="arm_link4">
    <inertial>
      <origin xyz="0 0 0.0405" rpy="0 0 0"/>
      <mass value="0.77"/>
      <inertia ixx="0.0005942475" ixy="0" ixz="0" iyy="0.0005942475" iyz="0" izz="0.0003465"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.0405" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.081"/></geometry>
      <material name="arm_blue"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.0405" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.081"/></geometry>
    </collision>
  </link>
  <joint name="arm_joint4" type="revolute">
    <parent link="arm_link3"/>
    <child link="arm_link4"/>
    <origin xyz="0 0 0.135" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0.1" friction="0"/>
    <limit lower="-2.9" upper="2.9" effort="20" velocity="3"/>
  </joint>
  <link name="arm_link5">
    <inertial>
      <origin xyz="0 0 0.0685" rpy="0 0 0"/>
      <mass value="0.69"/>
      <inertia ixx="0.0012344675" ixy="0" ixz="0" iyy="0.0012344675" iyz="0" izz="0.0003105"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.0685" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.137"/></geometry>
      <material name="arm_orange"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.0685" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.137"/></geometry>
    </collision>
  </link>
  <joint name="arm_joint5" type="revolute">
    <parent link="arm_link4"/>
    <child link="arm_link5"/>
    <origin xyz="0 0 0.081" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <dynamics damping="0.1" friction="0"/>
    <limit lower="-2.9" upper="2.9" effort="20" velocity="3"/>
  </joint>
  <link name="tool">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.02"/></geometry>
      <material name="tool_red"/>
    </visual>
  </link>
  <joint name="tool_joint" type="fixed">
    <parent link="arm_link5"/>
    <child link="tool"/>
    <origin xyz="0 0 0.137" rpy="0 0 0"/>
  </joint>
</robot>
