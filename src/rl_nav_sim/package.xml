<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>rl_nav_sim</name>
  <version>0.1.0</version>
  <description>Fast 2D simulators of differential-drive robots with lidar for rl_nav: sim_node
    (pymunk physics), the reference implementation of the rl_nav simulator contract (scan, odom,
    goal, contact, /clock, reset), and kinematic_sim (no physics engine, another lidar model).</description>
  <maintainer email="maintainers@rl-nav.dev">rl_nav maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>tf2_msgs</exec_depend>
  <exec_depend>rl_nav_msgs</exec_depend>
  <exec_depend>rl_nav_common</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-pil</exec_depend>
  <exec_depend>python3-pymunk-pip</exec_depend>
  <exec_depend>python3-gymnasium-pip</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-flake8</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
