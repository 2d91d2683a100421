<?xml version="1.0"?>
<!-- mini_base_description/urdf/robot.urdf.xacro (default arguments) expanded by hand,
     with its formulas evaluated by hand: the reference for tests/test_description.py. -->
<robot name="mini_expected">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.125"/>
      <mass value="12"/>
      <!-- 12/12 (0.4^2 + 0.15^2), 12/12 (0.5^2 + 0.15^2), 12/12 (0.5^2 + 0.4^2) -->
      <inertia ixx="0.1825" ixy="0" ixz="0" iyy="0.2725" iyz="0" izz="0.41"/>
    </inertial>
  </link>
  <link name="left_wheel_link">
    <inertial>
      <mass value="0.8"/>
      <!-- 0.8 (3 0.08^2 + 0.04^2) / 12, 0.8 0.08^2 / 2 -->
      <inertia ixx="0.00138666666666667" ixy="0" ixz="0" iyy="0.00256" iyz="0" izz="0.00138666666666667"/>
    </inertial>
    <collision>
      <origin rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.08" length="0.04"/></geometry>
    </collision>
  </link>
  <joint name="left_wheel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="left_wheel_link"/>
    <origin xyz="0 0.21 0.08"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0.01"/>
    <limit effort="20" velocity="30"/>
  </joint>
  <link name="right_wheel_link">
    <inertial>
      <mass value="0.8"/>
      <inertia ixx="0.00138666666666667" ixy="0" ixz="0" iyy="0.00256" iyz="0" izz="0.00138666666666667"/>
    </inertial>
    <collision>
      <origin rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.08" length="0.04"/></geometry>
    </collision>
  </link>
  <joint name="right_wheel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="right_wheel_link"/>
    <origin xyz="0 -0.21 0.08"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0.01"/>
    <limit effort="20" velocity="30"/>
  </joint>
  <link name="arm_link">
    <inertial>
      <origin xyz="0.2 0 0"/>
      <mass value="2"/>
      <!-- 2/12 (0.05^2 + 0.05^2), 2/12 (0.4^2 + 0.05^2) -->
      <inertia ixx="0.000833333333333333" ixy="0" ixz="0" iyy="0.0270833333333333" iyz="0" izz="0.0270833333333333"/>
    </inertial>
  </link>
  <joint name="shoulder_joint" type="revolute">
    <parent link="base_link"/>
    <child link="arm_link"/>
    <!-- 0.125 + 0.15 / 2 + 0.05 -->
    <origin xyz="0.1 0 0.25"/>
    <axis xyz="0 0 1"/>
    <!-- 150 degrees -->
    <limit lower="-2.61799387799149" upper="2.61799387799149" effort="30" velocity="2"/>
  </joint>
  <link name="forearm_link">
    <inertial>
      <origin xyz="0.15 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.000266666666666667" ixy="0" ixz="0" iyy="0.00763333333333333" iyz="0" izz="0.00763333333333333"/>
    </inertial>
  </link>
  <joint name="elbow_joint" type="revolute">
    <parent link="arm_link"/>
    <child link="forearm_link"/>
    <origin xyz="0.4 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" effort="20" velocity="2"/>
  </joint>
  <link name="finger_left_link">
    <inertial>
      <origin xyz="0.02 0 0"/>
      <mass value="0.05"/>
      <!-- 0.05/12 (0.01^2 + 0.02^2), 0.05/12 (0.04^2 + 0.02^2), 0.05/12 (0.04^2 + 0.01^2) -->
      <inertia ixx="2.08333333333333e-06" ixy="0" ixz="0" iyy="8.33333333333333e-06" iyz="0" izz="7.08333333333333e-06"/>
    </inertial>
  </link>
  <joint name="finger_left_joint" type="prismatic">
    <parent link="forearm_link"/>
    <child link="finger_left_link"/>
    <origin xyz="0.3 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.04" effort="10" velocity="0.1"/>
  </joint>
  <link name="finger_right_link">
    <inertial>
      <origin xyz="0.02 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="2.08333333333333e-06" ixy="0" ixz="0" iyy="8.33333333333333e-06" iyz="0" izz="7.08333333333333e-06"/>
    </inertial>
  </link>
  <joint name="finger_right_joint" type="prismatic">
    <parent link="forearm_link"/>
    <child link="finger_right_link"/>
    <origin xyz="0.3 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.04" effort="10" velocity="0.1"/>
    <mimic joint="finger_left_joint" multiplier="1" offset="0"/>
  </joint>
  <link name="tool"/>
  <joint name="tool_joint" type="fixed">
    <parent link="forearm_link"/>
    <child link="tool"/>
    <origin xyz="0.34 0 0"/>
  </joint>
</robot>
