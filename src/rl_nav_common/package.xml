<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>rl_nav_common</name>
  <version>0.1.0</version>
  <description>What every rl_nav node shares and nothing more (no torch, no pymunk): the
    executable main (init, spin, clean SIGINT/SIGTERM shutdown, exit codes), parameter tables
    declared with full descriptors, the QoS profiles of the topics, time-stamp conversions and
    the held-out evaluation seeds.</description>
  <maintainer email="maintainers@rl-nav.dev">rl_nav maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>python3-numpy</exec_depend>

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-flake8</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
