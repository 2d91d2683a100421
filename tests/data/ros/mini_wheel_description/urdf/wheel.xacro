<?xml version="1.0"?>
<!-- A drive wheel on a continuous joint about the body's y axis. With mesh:='' its
     geometry is a cylinder; otherwise the mesh (a package:// path), placed by
     mesh_rpy and scaled by mesh_scale, is its visual and collision geometry. -->
<robot xmlns:xacro="http://www.ros.org/wiki/xacro">

  <xacro:macro name="cylinder_inertial" params="mass radius length">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="${mass}"/>
      <!-- the cylinder's axis is the link's y axis -->
      <inertia ixx="${mass * (3 * radius**2 + length**2) / 12}" ixy="0" ixz="0"
               iyy="${mass * radius**2 / 2}" iyz="0"
               izz="${mass * (3 * radius**2 + length**2) / 12}"/>
    </inertial>
  </xacro:macro>

  <xacro:macro name="wheel_geometry" params="radius width mesh mesh_rpy mesh_scale">
    <xacro:if value="${mesh == ''}">
      <origin xyz="0 0 0" rpy="${pi / 2} 0 0"/>
      <geometry><cylinder radius="${radius}" length="${width}"/></geometry>
    </xacro:if>
    <xacro:unless value="${mesh == ''}">
      <origin xyz="0 0 0" rpy="${mesh_rpy}"/>
      <geometry><mesh filename="${mesh}" scale="${mesh_scale}"/></geometry>
    </xacro:unless>
  </xacro:macro>

  <xacro:macro name="wheel" params="prefix side reflect parent radius width mass separation
                                    mesh:='' mesh_rpy:='0 0 0' mesh_scale:='1 1 1'">
    <link name="${prefix}${side}_wheel_link">
      <xacro:cylinder_inertial mass="${mass}" radius="${radius}" length="${width}"/>
      <visual>
        <xacro:wheel_geometry radius="${radius}" width="${width}" mesh="${mesh}" mesh_rpy="${mesh_rpy}"
                              mesh_scale="${mesh_scale}"/>
        <material name="wheel_black"><color rgba="0.1 0.1 0.1 1"/></material>
      </visual>
      <collision>
        <xacro:wheel_geometry radius="${radius}" width="${width}" mesh="${mesh}" mesh_rpy="${mesh_rpy}"
                              mesh_scale="${mesh_scale}"/>
      </collision>
    </link>
    <joint name="${prefix}${side}_wheel_joint" type="continuous">
      <parent link="${parent}"/>
      <child link="${prefix}${side}_wheel_link"/>
      <origin xyz="0 ${reflect * separation / 2} ${radius}" rpy="0 0 0"/>
      <axis xyz="0 1 0"/>
      <dynamics damping="0.01" friction="0"/>
      <limit effort="20" velocity="30"/>
    </joint>
  </xacro:macro>
</robot>
