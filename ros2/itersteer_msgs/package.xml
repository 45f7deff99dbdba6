<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>itersteer_msgs</name>
  <version>0.1.0</version>
  <description>
    The messages of itersteer's ROS 2 bags that no standard type fits: the
    robot's estimated, true and reference state along the path, the limit
    checks, tracking errors, the estimator's state, each plan's profile and
    the planner's statistics and solve times.
  </description>
  <maintainer email="itersteer@example.invalid">itersteer developers</maintainer>
  <license>MIT OR Apache-2.0</license>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>

  <depend>std_msgs</depend>

  <exec_depend>rosidl_default_runtime</exec_depend>

  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
