<?xml version="1.0"?>
<robot name="omni_platform">
  <material name="platform_grey"><color rgba="0.55 0.57 0.6 1"/></material>
  <material name="wheel_black"><color rgba="0.1 0.1 0.1 1"/></material>
  <material name="arm_orange"><color rgba="0.95 0.5 0.1 1"/></material>
  <material name="arm_blue"><color rgba="0.15 0.4 0.8 1"/></material>
  <material name="tool_red"><color rgba="0.85 0.1 0.1 1"/></material>
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.1245" rpy="0 0 0"/>
      <mass value="30"/>
      <inertia ixx="0.725" ixy="0" ixz="0" iyy="0.725" iyz="0" izz="0.9375"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.1245" rpy="0 0 0"/>
      <geometry><cylinder radius="0.16799999999999998" length="0.2"/></geometry>
      <material name="platform_grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.1245" rpy="0 0 0"/>
      <geometry><cylinder radius="0.16799999999999998" length="0.2"/></geometry>
    </collision>
  </link>
  <link name="wheel1_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.00011253125" ixy="0" ixz="0" iyy="0.0001500625" iyz="0" izz="0.00011253125"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.0245" length="0.03"/></geometry>
      <material name="wheel_black"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.0245" length="0.03"/></geometry>
    </collision>
  </link>
  <joint name="wheel1_joint" type="continuous">
    <parent link="base_link"/>
    <child link="wheel1_link"/>
    <origin xyz="1.0899356512411443e-17 0.17799999999999999 0.0245" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0.1" friction="0"/>
    <limit effort="100" velocity="50"/>
  </joint>
  <link name="wheel2_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.00011253125" ixy="0" ixz="0" iyy="0.0001500625" iyz="0" izz="0.00011253125"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.0245" length="0.03"/></geometry>
      <material name="wheel_black"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.0245" length="0.03"/></geometry>
    </collision>
  </link>
  <joint name="wheel2_joint" type="continuous">
    <parent link="base_link"/>
    <child link="wheel2_link"/>
    <origin xyz="-0.15415252187363007 -0.08900000000000001 0.0245" rpy="0 0 2.0943951023931957"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0.1" friction="0"/>
    <limit effort="100" velocity="50"/>
  </joint>
  <link name="wheel3_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.00011253125" ixy="0" ixz="0" iyy="0.0001500625" iyz="0" izz="0.00011253125"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.0245" length="0.03"/></geometry>
      <material name="wheel_black"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.0245" length="0.03"/></geometry>
    </collision>
  </link>
  <joint name="wheel3_joint" type="continuous">
    <parent link="base_link"/>
    <child link="wheel3_link"/>
    <origin xyz="0.15415252187363002 -0.089000000000000079 0.0245" rpy="0 0 4.1887902047863905"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0.1" friction="0"/>
    <limit effort="100" velocity="50"/>
  </joint>
  <link name="arm_mount">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
  <joint name="arm_mount_joint" type="fixed">
    <parent link="base_link"/>
    <child link="arm_mount"/>
    <origin xyz="0 0 0.2245" rpy="0 0 0"/>
  </joint>
</robot>
