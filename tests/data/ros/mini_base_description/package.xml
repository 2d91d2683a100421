<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>mini_base_description</name>
  <version>0.1.0</version>
  <description>A small differential-drive mobile manipulator, described the way ROS description packages are (mm-dyn test data).</description>
  <maintainer email="mm-dyn@example.org">mm-dyn</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <exec_depend>mini_wheel_description</exec_depend>
  <exec_depend>xacro</exec_depend>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
