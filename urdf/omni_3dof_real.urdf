<?xml version="1.0"?>
<robot name="omni_3dof_real">
  <material name="platform_grey"><color rgba="0.55 0.57 0.6 1"/></material>
  <material name="wheel_black"><color rgba="0.1 0.1 0.1 1"/></material>
  <material name="arm_orange"><color rgba="0.95 0.5 0.1 1"/></material>
  <material name="arm_blue"><color rgba="0.15 0.4 0.8 1"/></material>
  <material name="tool_red"><color rgba="0.85 0.1 0.1 1"/></material>
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.1245" rpy="0 0 0"/>
      <mass value="33"/>
      <inertia ixx="0.7975" ixy="0" ixz="0" iyy="0.7975" iyz="0" izz="0.984375"/>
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
      <mass value="0.525"/>
      <inertia ixx="0.0001181578125" ixy="0" ixz="0" iyy="0.000157565625" iyz="0" izz="0.0001181578125"/>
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
    <dynamics damping="0.13" friction="0"/>
    <limit effort="100" velocity="50"/>
  </joint>
  <link name="wheel2_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.525"/>
      <inertia ixx="0.0001181578125" ixy="0" ixz="0" iyy="0.000157565625" iyz="0" izz="0.0001181578125"/>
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
    <dynamics damping="0.13" friction="0"/>
    <limit effort="100" velocity="50"/>
  </joint>
  <link name="wheel3_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.525"/>
      <inertia ixx="0.0001181578125" ixy="0" ixz="0" iyy="0.000157565625" iyz="0" izz="0.0001181578125"/>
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
    <dynamics damping="0.13" friction="0"/>
    <limit effort="100" velocity="50"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0 0 0.0775" rpy="0 0 0"/>
      <mass value="1.375"/>
      <inertia ixx="0.00228340625" ixy="0" ixz="0" iyy="0.00228340625" iyz="0" izz="0.0006496875"/>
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
  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0.2245" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <dynamics damping="0.13" friction="0"/>
    <limit lower="-3.1416" upper="3.1416" effort="50" velocity="5"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0.25 0 0" rpy="0 0 0"/>
      <mass value="5.421"/>
      <inertia ixx="0.0046725" ixy="0" ixz="0" iyy="0.0283935" iyz="0" izz="0.0283935"/>
    </inertial>
    <visual>
      <origin xyz="0.25 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.02" length="0.5"/></geometry>
      <material name="arm_orange"/>
    </visual>
    <collision>
      <origin xyz="0.25 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.02" length="0.5"/></geometry>
    </collision>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 0.155" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <dynamics damping="0.13" friction="0"/>
    <limit lower="-3.1416" upper="3.1416" effort="50" velocity="5"/>
  </joint>
  <link name="link3">
    <inertial>
      <origin xyz="0.05 0 0" rpy="0 0 0"/>
      <mass value="1.079"/>
      <inertia ixx="0.0009345" ixy="0" ixz="0" iyy="0.000673" iyz="0" izz="0.000673"/>
    </inertial>
    <visual>
      <origin xyz="0.05 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.02" length="0.1"/></geometry>
      <material name="arm_blue"/>
    </visual>
    <collision>
      <origin xyz="0.05 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.02" length="0.1"/></geometry>
    </collision>
  </link>
  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.5 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <dynamics damping="0.13" friction="0"/>
    <limit lower="-3.1416" upper="3.1416" effort="50" velocity="5"/>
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
  <joint name="end_effector_joint" type="fixed">
    <parent link="link3"/>
    <child link="tool"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/>
  </joint>
</robot>
