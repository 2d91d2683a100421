<?xml version="1.0"?>
<robot name="caster_2dof">
  <material name="platform_grey"><color rgba="0.55 0.57 0.6 1"/></material>
  <material name="wheel_black"><color rgba="0.1 0.1 0.1 1"/></material>
  <material name="arm_orange"><color rgba="0.95 0.5 0.1 1"/></material>
  <material name="arm_blue"><color rgba="0.15 0.4 0.8 1"/></material>
  <material name="tool_red"><color rgba="0.85 0.1 0.1 1"/></material>
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.125" rpy="0 0 0"/>
      <mass value="20"/>
      <inertia ixx="0.3041666667" ixy="0" ixz="0" iyy="0.6375" iyz="0" izz="0.8666666667"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.12499999999999999" rpy="0 0 0"/>
      <geometry><box size="0.6 0.4 0.15"/></geometry>
      <material name="platform_grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.12499999999999999" rpy="0 0 0"/>
      <geometry><box size="0.6 0.4 0.15"/></geometry>
    </collision>
  </link>
  <link name="left_wheel_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.002633333333" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.002633333333"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.1" length="0.04"/></geometry>
      <material name="wheel_black"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.1" length="0.04"/></geometry>
    </collision>
  </link>
  <joint name="left_wheel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="left_wheel_link"/>
    <origin xyz="0 0.2 0.1" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0" friction="0"/>
    <limit effort="100" velocity="50"/>
  </joint>
  <link name="right_wheel_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.002633333333" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.002633333333"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.1" length="0.04"/></geometry>
      <material name="wheel_black"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.1" length="0.04"/></geometry>
    </collision>
  </link>
  <joint name="right_wheel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="right_wheel_link"/>
    <origin xyz="0 -0.2 0.1" rpy="0 0 0"/>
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
    <origin xyz="0.25 0 0.2" rpy="0 0 0"/>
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
  <link name="caster_front_fork">
    <inertial>
      <origin xyz="-0.015 0 -0.04" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.0002" iyz="0" izz="0.0001"/>
    </inertial>
    <visual>
      <origin xyz="-0.015 0 -0.039999999999999994" rpy="0 0 0"/>
      <geometry><box size="0.04 0.03 0.06"/></geometry>
      <material name="arm_blue"/>
    </visual>
    <collision>
      <origin xyz="-0.015 0 -0.039999999999999994" rpy="0 0 0"/>
      <geometry><box size="0.04 0.03 0.06"/></geometry>
    </collision>
  </link>
  <joint name="caster_front_swivel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="caster_front_fork"/>
    <origin xyz="0.25 0 0.12" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <dynamics damping="0" friction="0"/>
    <limit effort="100" velocity="50"/>
  </joint>
  <link name="caster_front_wheel">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.15"/>
      <inertia ixx="6.5e-05" ixy="0" ixz="0" iyy="0.00012" iyz="0" izz="6.5e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.04" length="0.02"/></geometry>
      <material name="wheel_black"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.04" length="0.02"/></geometry>
    </collision>
  </link>
  <joint name="caster_front_wheel_joint" type="continuous">
    <parent link="caster_front_fork"/>
    <child link="caster_front_wheel"/>
    <origin xyz="-0.03 0 -0.07999999999999999" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0" friction="0"/>
    <limit effort="100" velocity="50"/>
  </joint>
  <link name="caster_rear_fork">
    <inertial>
      <origin xyz="-0.015 0 -0.04" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.0002" iyz="0" izz="0.0001"/>
    </inertial>
    <visual>
      <origin xyz="-0.015 0 -0.039999999999999994" rpy="0 0 0"/>
      <geometry><box size="0.04 0.03 0.06"/></geometry>
      <material name="arm_blue"/>
    </visual>
    <collision>
      <origin xyz="-0.015 0 -0.039999999999999994" rpy="0 0 0"/>
      <geometry><box size="0.04 0.03 0.06"/></geometry>
    </collision>
  </link>
  <joint name="caster_rear_swivel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="caster_rear_fork"/>
    <origin xyz="-0.25 0 0.12" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <dynamics damping="0" friction="0"/>
    <limit effort="100" velocity="50"/>
  </joint>
  <link name="caster_rear_wheel">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.15"/>
      <inertia ixx="6.5e-05" ixy="0" ixz="0" iyy="0.00012" iyz="0" izz="6.5e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.04" length="0.02"/></geometry>
      <material name="wheel_black"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.04" length="0.02"/></geometry>
    </collision>
  </link>
  <joint name="caster_rear_wheel_joint" type="continuous">
    <parent link="caster_rear_fork"/>
    <child link="caster_rear_wheel"/>
    <origin xyz="-0.03 0 -0.07999999999999999" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0" friction="0"/>
    <limit effort="100" velocity="50"/>
  </joint>
</robot>
