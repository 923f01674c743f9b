<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>aita_nest</name>
  <version>0.1.0</version>
  <description>The CAITA information centre as a ROS 2 node serving robots' reports.</description>
  <maintainer email="maintainers@aita.invalid">AITA maintainers</maintainer>
  <license>MIT</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>aita_allocators</exec_depend>
  <exec_depend>aita_msgs</exec_depend>
  <exec_depend>aita_sim</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
