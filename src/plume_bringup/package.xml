<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>plume_bringup</name>
  <version>0.1.0</version>
  <description>Mission launcher, bag recorder (rosbags MCAP) and bag analysis for the plume tracing system.</description>
  <maintainer email="maintainers@plume-tracing.org">Plume tracing maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>plume_common</exec_depend>
  <exec_depend>plume_msgs</exec_depend>
  <exec_depend>plume_sim</exec_depend>
  <exec_depend>formation_control</exec_depend>
  <exec_depend>range_follower</exec_depend>
  <exec_depend>sensor_drivers</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-rosbags-pip</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>
  <exec_depend>python3-distributed-pip</exec_depend>
  <exec_depend>python3-foxglove-sdk-pip</exec_depend>
  <test_depend>python3-websockets</test_depend>
  <test_depend>python3-mcap-ros2-support-pip</test_depend>

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
