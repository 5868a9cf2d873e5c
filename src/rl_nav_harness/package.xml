<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>rl_nav_harness</name>
  <version>0.1.0</version>
  <description>Reliability and test harnesses around the rl_nav nodes, which a robot does
    not need: fuzz (hostile messages to every node input), chaos (kill and restart),
    soak (hours of training, sampled), multihost and actor_host (actor hosts and a learner
    host, network namespaces), topic_probe, and a headless Chromium driver for page
    tests.</description>
  <maintainer email="maintainers@rl-nav.dev">rl_nav maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>rl_nav_common</exec_depend>
  <exec_depend>rl_nav_msgs</exec_depend>
  <exec_depend>rl_nav_agent</exec_depend>
  <exec_depend>rl_nav_sim</exec_depend>
  <exec_depend>rl_nav_tools</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-torch-pip</exec_depend>
  <exec_depend>python3-rosbags-pip</exec_depend>
  <exec_depend>python3-websockets-pip</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-flake8</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
