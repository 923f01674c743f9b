<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>aita_tools</name>
  <version>0.1.0</version>
  <description>The aita command: launcher, recorder, DDS containment, topic/node/bag inspection, benchmarks.</description>
  <maintainer email="maintainers@aita.invalid">AITA maintainers</maintainer>
  <license>MIT</license>

  <exec_depend>python3-dask</exec_depend>
  <exec_depend>python3-foxglove-sdk-pip</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-mcap</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-rosbags</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>aita_allocators</exec_depend>
  <exec_depend>aita_msgs</exec_depend>
  <exec_depend>aita_sim</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
