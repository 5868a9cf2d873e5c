# rosdep keys for Python dependencies that the ROS rosdistro database does not (yet) define.
# On a real ROS install, register this file once:
#   echo "yaml file://$PWD/rosdep/rl_nav.yaml" | sudo tee /etc/ros/rosdep/sources.list.d/50-rl-nav.list
#   rosdep update && rosdep install --from-paths src --ignore-src -y
# Keys follow the rosdistro convention <python3-name>-pip for pip-installed packages.
python3-pymunk-pip:
  debian:
    pip:
      packages: [pymunk]
  ubuntu:
    pip:
      packages: [pymunk]
python3-rosbags-pip:
  debian:
    pip:
      packages: [rosbags]
  ubuntu:
    pip:
      packages: [rosbags]
python3-torch-pip:
  debian:
    pip:
      packages: [torch]
  ubuntu:
    pip:
      packages: [torch]
python3-gymnasium-pip:
  debian:
    pip:
      packages: [gymnasium]
  ubuntu:
    pip:
      packages: [gymnasium]
