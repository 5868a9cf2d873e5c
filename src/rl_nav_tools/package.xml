<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>rl_nav_tools</name>
  <version>0.1.0</version>
  <description>Tools around the rl_nav nodes: recorder_node (rosbag2 bags with rosbags, QoS
    matched to the publishers), relay_node, bag_summary, evaluate (held-out seeds, SPL,
    trajectory pictures), demo (train through the real nodes, evaluate in both
    simulators, an HTML report), viz_node (a live Foxglove view), the gymnasium task
    RlNav-v0, with the process launcher the pip environment needs.</description>
  <maintainer email="maintainers@rl-nav.dev">rl_nav maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>rl_nav_common</exec_depend>
  <exec_depend>rl_nav_msgs</exec_depend>
  <exec_depend>rl_nav_agent</exec_depend>
  <exec_depend>rl_nav_sim</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-gymnasium-pip</exec_depend>
  <exec_depend>python3-gymnasium-robotics-pip</exec_depend>
  <exec_depend>python3-foxglove-sdk-pip</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-torch-pip</exec_depend>
  <exec_depend>python3-optuna-pip</exec_depend>
  <exec_depend>python3-onnx-pip</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-flake8</test_depend>
  <test_depend>python3-protobuf-pip</test_depend>
  <test_depend>python3-stable-baselines3-pip</test_depend>
  <test_depend>python3-onnxruntime-pip</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
