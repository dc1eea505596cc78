<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>auv_dock_sim</name>
  <version>0.1.0</version>
  <description>Simulation for AUV docking: 6-DoF vehicle, thrusters, currents, navigation and USBL noise, scenarios, MCAP recording/replay, Monte Carlo campaigns and the auv-dock command.</description>
  <maintainer email="auv-dock@example.org">auv-dock maintainers</maintainer>
  <license>Apache-2.0</license>

  <!-- Every dependency is what the package's Python sources import (test/unit/test_package_deps.py
       checks both ways). Keys are ROS package names or rosdep keys of ros/rosdistro
       rosdep/python.yaml (mcap-ros2-support and python3-rosbags-pip are rosdep's pip keys).
       The lifecycle and diagnostics of vehicle_sim come with auv_dock_guidance's ManagedNode
       (its lifecycle_msgs, diagnostic_msgs): no direct import here, so no key. -->
  <exec_depend>auv_dock_guidance</exec_depend>
  <exec_depend>auv_dock_msgs</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>casadi-pip</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>
  <exec_depend>mcap-ros2-support</exec_depend>

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-rosbags-pip</test_depend>

  <export>
    <build_type>ament_python</build_type>
    <!-- Imported PyPI distributions that have no rosdep key (rosdep ignores <export>; pip installs
         them, e.g. from the repository's requirements.txt): mcap (the MCAP reader/writer; pulled in
         by mcap-ros2-support too) and distributed (dask.distributed, the campaign scheduler;
         requires dask). -->
    <pip_depend>mcap</pip_depend>
    <pip_depend>distributed</pip_depend>
    <!-- run by the recording tests (`pymcap-cli doctor`, found beside the Python interpreter) -->
    <pip_test_depend>pymcap-cli</pip_test_depend>
  </export>
</package>
