<?xml version="1.0"?>
<!-- mini: a differential-drive base with a two-link arm and a parallel gripper.
     xacro arguments: prefix (names), arm_length [m], wheel_mesh (a package:// mesh
     for the wheels instead of cylinders), wheel_mesh_rpy, wheel_mesh_scale. -->
<robot xmlns:xacro="http://www.ros.org/wiki/xacro" name="mini">
  <xacro:arg name="prefix" default=""/>
  <xacro:arg name="arm_length" default="0.4"/>
  <xacro:arg name="wheel_mesh" default=""/>
  <xacro:arg name="wheel_mesh_rpy" default="0 0 0"/>
  <xacro:arg name="wheel_mesh_scale" default="1 1 1"/>

  <xacro:property name="prefix" value="$(arg prefix)"/>
  <xacro:property name="arm_length" value="$(arg arm_length)"/>
  <xacro:property name="forearm_length" value="0.3"/>
  <xacro:property name="wheel_radius" value="0.08"/>
  <xacro:property name="wheel_width" value="0.04"/>
  <xacro:property name="wheel_separation" value="0.42"/>
  <xacro:property name="base_size" value="${dict(x=0.5, y=0.4, z=0.15)}"/>
  <xacro:property name="base_height" value="${wheel_radius + 0.045}"/>

  <xacro:include filename="$(find mini_wheel_description)/urdf/wheel.xacro"/>
  <xacro:include filename="$(find mini_base_description)/urdf/inertials.xacro"/>

  <link name="${prefix}base_link">
    <xacro:box_inertial mass="12" x="${base_size['x']}" y="${base_size['y']}" z="${base_size['z']}"
                        xyz="0 0 ${base_height}"/>
    <visual>
      <origin xyz="0 0 ${base_height}" rpy="0 0 0"/>
      <geometry><box size="${base_size['x']} ${base_size['y']} ${base_size['z']}"/></geometry>
    </visual>
  </link>

  <xacro:macro name="drive_wheel" params="side reflect">
    <xacro:wheel prefix="${prefix}" side="${side}" reflect="${reflect}" parent="${prefix}base_link"
                 radius="${wheel_radius}" width="${wheel_width}" mass="0.8" separation="${wheel_separation}"
                 mesh="$(arg wheel_mesh)" mesh_rpy="$(arg wheel_mesh_rpy)" mesh_scale="$(arg wheel_mesh_scale)"/>
  </xacro:macro>
  <xacro:drive_wheel side="left" reflect="1"/>
  <xacro:drive_wheel side="right" reflect="-1"/>

  <link name="${prefix}arm_link">
    <xacro:box_inertial mass="2" x="${arm_length}" y="0.05" z="0.05" xyz="${arm_length / 2} 0 0"/>
  </link>
  <joint name="${prefix}shoulder_joint" type="revolute">
    <parent link="${prefix}base_link"/>
    <child link="${prefix}arm_link"/>
    <origin xyz="0.1 0 ${base_height + base_size['z'] / 2 + 0.05}" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="${-radians(150)}" upper="${radians(150)}" effort="30" velocity="2"/>
  </joint>
  <link name="${prefix}forearm_link">
    <xacro:box_inertial mass="1" x="${forearm_length}" y="0.04" z="0.04" xyz="${forearm_length / 2} 0 0"/>
  </link>
  <joint name="${prefix}elbow_joint" type="revolute">
    <parent link="${prefix}arm_link"/>
    <child link="${prefix}forearm_link"/>
    <origin xyz="${arm_length} 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" effort="20" velocity="2"/>
  </joint>

  <xacro:macro name="finger" params="side reflect">
    <link name="${prefix}finger_${side}_link">
      <xacro:box_inertial mass="0.05" x="0.04" y="0.01" z="0.02" xyz="0.02 0 0"/>
    </link>
    <joint name="${prefix}finger_${side}_joint" type="prismatic">
      <parent link="${prefix}forearm_link"/>
      <child link="${prefix}finger_${side}_link"/>
      <origin xyz="${forearm_length} 0 0" rpy="0 0 0"/>
      <axis xyz="0 ${reflect} 0"/>
      <limit lower="0" upper="0.04" effort="10" velocity="0.1"/>
      <xacro:if value="${side == 'right'}">
        <mimic joint="${prefix}finger_left_joint" multiplier="1" offset="0"/>
      </xacro:if>
    </joint>
  </xacro:macro>
  <xacro:finger side="left" reflect="1"/>
  <xacro:finger side="right" reflect="-1"/>

  <link name="${prefix}tool"/>
  <joint name="${prefix}tool_joint" type="fixed">
    <parent link="${prefix}forearm_link"/>
    <child link="${prefix}tool"/>
    <origin xyz="${forearm_length + 0.04} 0 0" rpy="0 0 0"/>
  </joint>
</robot>
