<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>rl_nav_agent</name>
  <version>0.1.0</version>
  <description>Online deep-RL navigation over ROS 2 topics: agent_node (acts from scans and
    odometry) and trainer_node (learns from the agents' transitions and sends weights back),
    with SAC, TD3, DDPG, PPO, A2C and REINFORCE in PyTorch. Needs rclpy, numpy and torch (and
    rosbags for warm starts from bags), no simulator.</description>
  <maintainer email="maintainers@rl-nav.dev">rl_nav maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>rl_nav_msgs</exec_depend>
  <exec_depend>rl_nav_common</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-torch-pip</exec_depend>
  <exec_depend>python3-rosbags-pip</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-tensorboard-pip</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-flake8</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
