<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>auv_dock_sim</name>
  <version>0.1.0</version>
  <description>Simulation for AUV docking: 6-DoF vehicle, thrusters, currents, navigation and USBL noise, scenarios, MCAP recording/replay, Monte Carlo campaigns and the auv-dock command.</description>
  <maintainer email="auv-dock@example.org">auv-dock maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>auv_dock_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <!-- casadi (>= 3.8, with IPOPT) is also required at run time but has no rosdep key:
       it is installed from PyPI (requirements.txt / constraints.txt at the repository root). -->

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
