<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>aita_allocators</name>
  <version>0.1.0</version>
  <description>Task allocators for robot swarms (AITA, CAITA, DAITA, RND, GTA, PSI, response threshold) as pure Python, and the per-robot ROS 2 allocator node.</description>
  <maintainer email="maintainers@aita.invalid">AITA maintainers</maintainer>
  <license>MIT</license>

  <exec_depend>python3-numba</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rosidl_parser</exec_depend>
  <exec_depend>aita_msgs</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
