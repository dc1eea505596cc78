<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>auv_dock_guidance</name>
  <version>0.1.0</version>
  <description>Docking guidance for an AUV: IDVD and pseudospectral trajectory generation, receding-horizon replanning, sliding-mode control and USBL-based docking-station estimation.</description>
  <maintainer email="auv-dock@example.org">auv-dock maintainers</maintainer>
  <license>Apache-2.0</license>

  <!-- Every dependency is what the package's Python sources import (test/unit/test_package_deps.py
       checks both ways). Keys are ROS package names or rosdep keys of ros/rosdistro
       rosdep/python.yaml; casadi-pip is rosdep's pip key for casadi (>= 3.8, with IPOPT: PyPI only). -->
  <exec_depend>rclpy</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>lifecycle_msgs</exec_depend>          <!-- rclpy.lifecycle -->
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>auv_dock_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>  <!-- plots.py, the figures of auv-dock plan -->
  <exec_depend>casadi-pip</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
