<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>auv_dock_msgs</name>
  <version>0.1.0</version>
  <description>Messages of the AUV docking guidance stack: USBL fixes, reference trajectories,
    planner status, no-fly zones and docking reports (SI units, NED frame).</description>
  <maintainer email="auv-dock@example.org">auv-dock maintainers</maintainer>
  <license>Apache-2.0</license>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>

  <!-- the packages the .msg fields name (std_msgs/Header), also the rosidl DEPENDENCIES in
       CMakeLists.txt; test/unit/test_package_deps.py keeps the three in step -->
  <depend>std_msgs</depend>

  <exec_depend>rosidl_default_runtime</exec_depend>

  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
