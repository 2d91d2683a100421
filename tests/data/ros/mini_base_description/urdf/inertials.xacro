<?xml version="1.0"?>
<robot xmlns:xacro="http://www.ros.org/wiki/xacro">
  <!-- solid box of size (x, y, z) [m] and mass [kg], its centre at xyz -->
  <xacro:macro name="box_inertial" params="mass x y z xyz:='0 0 0'">
    <inertial>
      <origin xyz="${xyz}" rpy="0 0 0"/>
      <mass value="${mass}"/>
      <inertia ixx="${mass / 12 * (y*y + z*z)}" ixy="0" ixz="0"
               iyy="${mass / 12 * (x*x + z*z)}" iyz="0"
               izz="${mass / 12 * (x*x + y*y)}"/>
    </inertial>
  </xacro:macro>
</robot>
