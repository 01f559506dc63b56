<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>dct_msgs_py</name>
  <version>0.1.0</version>
  <description>Message contract of the DCT SIL testbench: topic names, QoS profiles, name lists, conversions between core dataclasses and common_interfaces messages and their wire codecs; and what the nodes share: their runtime helpers and the typed, range-checked YAML configuration of the plant's parameters and the TCU's calibration.</description>
  <maintainer email="dct-sil@example.org">DCT SIL testbench maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>ament_index_python</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
