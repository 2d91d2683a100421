<?xml version="1.0"?>
<robot name="pr2_base_2dof">
  <material name="platform_grey"><color rgba="0.55 0.57 0.6 1"/></material>
  <material name="wheel_black"><color rgba="0.1 0.1 0.1 1"/></material>
  <material name="arm_orange"><color rgba="0.95 0.5 0.1 1"/></material>
  <material name="arm_blue"><color rgba="0.15 0.4 0.8 1"/></material>
  <material name="tool_red"><color rgba="0.85 0.1 0.1 1"/></material>
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.23" rpy="0 0 0"/>
      <mass value="50"/>
      <inertia ixx="2.025933333" ixy="0" ixz="0" iyy="2.025933333" iyz="0" izz="3.718533333"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.23" rpy="0 0 0"/>
      <geometry><box size="0.668 0.668 0.2"/></geometry>
      <material name="platform_grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.23" rpy="0 0 0"/>
      <geometry><box size="0.668 0.668 0.2"/></geometry>
    </collision>
  </link>
  <link name="fl_caster_rotation_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="3"/>
      <inertia ixx="0.005" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.005"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.1 0.1 0.1"/></geometry>
      <material name="arm_blue"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.1 0.1 0.1"/></geometry>
    </collision>
  </link>
  <joint name="fl_caster_rotation_joint" type="continuous">
    <parent link="base_link"/>
    <child link="fl_caster_rotation_link"/>
    <origin xyz="0.2246 0.2246 0.1072" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <dynamics damping="0" friction="0"/>
    <limit effort="100" velocity="50"/>
  </joint>
  <link name="fl_caster_l_wheel_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.44"/>
      <inertia ixx="0.0007288966667" ixy="0" ixz="0" iyy="0.00137302" iyz="0" izz="0.0007288966667"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.079" length="0.034"/></geometry>
      <material name="wheel_black"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.079" length="0.034"/></geometry>
    </collision>
  </link>
  <joint name="fl_caster_l_wheel_joint" type="continuous">
    <parent link="fl_caster_rotation_link"/>
    <child link="fl_caster_l_wheel_link"/>
    <origin xyz="0 0.049 -0.0282" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0" friction="0"/>
    <limit effort="100" velocity="50"/>
  </joint>
  <link name="fl_caster_r_wheel_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.44"/>
      <inertia ixx="0.0007288966667" ixy="0" ixz="0" iyy="0.00137302" iyz="0" izz="0.0007288966667"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.079" length="0.034"/></geometry>
      <material name="wheel_black"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.079" length="0.034"/></geometry>
    </collision>
  </link>
  <joint name="fl_caster_r_wheel_joint" type="continuous">
    <parent link="fl_caster_rotation_link"/>
    <child link="fl_caster_r_wheel_link"/>
    <origin xyz="0 -0.049 -0.0282" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0" friction="0"/>
    <limit effort="100" velocity="50"/>
  </joint>
  <link name="fr_caster_rotation_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="3"/>
      <inertia ixx="0.005" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.005"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.1 0.1 0.1"/></geometry>
      <material name="arm_blue"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.1 0.1 0.1"/></geometry>
    </collision>
  </link>
  <joint name="fr_caster_rotation_joint" type="continuous">
    <parent link="base_link"/>
    <child link="fr_caster_rotation_link"/>
    <origin xyz="0.2246 -0.2246 0.1072" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <dynamics damping="0" friction="0"/>
    <limit effort="100" velocity="50"/>
  </joint>
  <link name="fr_caster_l_wheel_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.44"/>
      <inertia ixx="0.0007288966667" ixy="0" ixz="0" iyy="0.00137302" iyz="0" izz="0.0007288966667"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.079" length="0.034"/></geometry>
      <material name="wheel_black"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.079" length="0.034"/></geometry>
    </collision>
  </link>
  <joint name="fr_caster_l_wheel_joint" type="continuous">
    <parent link="fr_caster_rotation_link"/>
    <child link="fr_caster_l_wheel_link"/>
    <origin xyz="0 0.049 -0.0282" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0" friction="0"/>
    <limit effort="100" velocity="50"/>
  </joint>
  <link name="fr_caster_r_wheel_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.44"/>
      <inertia ixx="0.0007288966667" ixy="0" ixz="0" iyy="0.00137302" iyz="0" izz="0.0007288966667"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.079" length="0.034"/></geometry>
      <material name="wheel_black"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.079" length="0.034"/></geometry>
    </collision>
  </link>
  <joint name="fr_caster_r_wheel_joint" type="continuous">
    <parent link="fr_caster_rotation_link"/>
    <child link="fr_caster_r_wheel_link"/>
    <origin xyz="0 -0.049 -0.0282" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0" friction="0"/>
    <limit effort="100" velocity="50"/>
  </joint>
  <link name="bl_caster_rotation_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="3"/>
      <inertia ixx="0.005" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.005"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.1 0.1 0.1"/></geometry>
      <material name="arm_blue"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.1 0.1 0.1"/></geometry>
    </collision>
  </link>
  <joint name="bl_caster_rotation_joint" type="continuous">
    <parent link="base_link"/>
    <child link="bl_caster_rotation_link"/>
    <origin xyz="-0.2246 0.2246 0.1072" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <dynamics damping="0" friction="0"/>
    <limit effort="100" velocity="50"/>
  </joint>
  <link name="bl_caster_l_wheel_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.44"/>
      <inertia ixx="0.0007288966667" ixy="0" ixz="0" iyy="0.00137302" iyz="0" izz="0.0007288966667"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.079" length="0.034"/></geometry>
      <material name="wheel_black"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.079" length="0.034"/></geometry>
    </collision>
  </link>
  <joint name="bl_caster_l_wheel_joint" type="continuous">
    <parent link="bl_caster_rotation_link"/>
    <child link="bl_caster_l_wheel_link"/>
    <origin xyz="0 0.049 -0.0282" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0" friction="0"/>
    <limit effort="100" velocity="50"/>
  </joint>
  <link name="bl_caster_r_wheel_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.44"/>
      <inertia ixx="0.0007288966667" ixy="0" ixz="0" iyy="0.00137302" iyz="0" izz="0.0007288966667"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.079" length="0.034"/></geometry>
      <material name="wheel_black"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.079" length="0.034"/></geometry>
    </collision>
  </link>
  <joint name="bl_caster_r_wheel_joint" type="continuous">
    <parent link="bl_caster_rotation_link"/>
    <child link="bl_caster_r_wheel_link"/>
    <origin xyz="0 -0.049 -0.0282" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0" friction="0"/>
    <limit effort="100" velocity="50"/>
  </joint>
  <link name="br_caster_rotation_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="3"/>
      <inertia ixx="0.005" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.005"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.1 0.1 0.1"/></geometry>
      <material name="arm_blue"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.1 0.1 0.1"/></geometry>
    </collision>
  </link>
  <joint name="br_caster_rotation_joint" type="continuous">
    <parent link="base_link"/>
    <child link="br_caster_rotation_link"/>
    <origin xyz="-0.2246 -0.2246 0.1072" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <dynamics damping="0" friction="0"/>
    <limit effort="100" velocity="50"/>
  </joint>
  <link name="br_caster_l_wheel_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.44"/>
      <inertia ixx="0.0007288966667" ixy="0" ixz="0" iyy="0.00137302" iyz="0" izz="0.0007288966667"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.079" length="0.034"/></geometry>
      <material name="wheel_black"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.079" length="0.034"/></geometry>
    </collision>
  </link>
  <joint name="br_caster_l_wheel_joint" type="continuous">
    <parent link="br_caster_rotation_link"/>
    <child link="br_caster_l_wheel_link"/>
    <origin xyz="0 0.049 -0.0282" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0" friction="0"/>
    <limit effort="100" velocity="50"/>
  </joint>
  <link name="br_caster_r_wheel_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.44"/>
      <inertia ixx="0.0007288966667" ixy="0" ixz="0" iyy="0.00137302" iyz="0" izz="0.0007288966667"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.079" length="0.034"/></geometry>
      <material name="wheel_black"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.079" length="0.034"/></geometry>
    </collision>
  </link>
  <joint name="br_caster_r_wheel_joint" type="continuous">
    <parent link="br_caster_rotation_link"/>
    <child link="br_caster_r_wheel_link"/>
    <origin xyz="0 -0.049 -0.0282" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0" friction="0"/>
    <limit effort="100" velocity="50"/>
  </joint>
  <link name="arm_mount">
    <inertial>
      <origin xyz="0 0 0.0125" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.0125" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.025"/></geometry>
      <material name="arm_blue"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.0125" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.025"/></geometry>
    </collision>
  </link>
  <joint name="arm_mount_joint" type="fixed">
    <parent link="base_link"/>
    <child link="arm_mount"/>
    <origin xyz="0.1 0 0.33" rpy="0 0 0"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0.25 0 0" rpy="0 0 0"/>
      <mass value="2"/>
      <inertia ixx="0.000625" ixy="0" ixz="0" iyy="0.04197916667" iyz="0" izz="0.04197916667"/>
    </inertial>
    <visual>
      <origin xyz="0.25 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.025" length="0.5"/></geometry>
      <material name="arm_orange"/>
    </visual>
    <collision>
      <origin xyz="0.25 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.025" length="0.5"/></geometry>
    </collision>
  </link>
  <link name="link2">
    <inertial>
      <origin xyz="0.15 0 0" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.0003125" ixy="0" ixz="0" iyy="0.00765625" iyz="0" izz="0.00765625"/>
    </inertial>
    <visual>
      <origin xyz="0.15 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.025" length="0.3"/></geometry>
      <material name="arm_blue"/>
    </visual>
    <collision>
      <origin xyz="0.15 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.025" length="0.3"/></geometry>
    </collision>
  </link>
  <joint name="joint1" type="revolute">
    <parent link="arm_mount"/>
    <child link="link1"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <dynamics damping="0" friction="0"/>
    <limit lower="-3.1416" upper="3.1416" effort="50" velocity="5"/>
  </joint>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.5 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <dynamics damping="0" friction="0"/>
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
      <geometry><sphere radius="0.03"/></geometry>
      <material name="tool_red"/>
    </visual>
  </link>
  <joint name="end_effector_joint" type="fixed">
    <parent link="link2"/>
    <child link="tool"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/>
  </joint>
</robot>
