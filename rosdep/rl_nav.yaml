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
python3-foxglove-sdk-pip:
  debian:
    pip:
      packages: [foxglove-sdk]
  ubuntu:
    pip:
      packages: [foxglove-sdk]
python3-tensorboard-pip:
  debian:
    pip:
      packages: [tensorboard]
  ubuntu:
    pip:
      packages: [tensorboard]
python3-stable-baselines3-pip:
  debian:
    pip:
      packages: [stable-baselines3]
  ubuntu:
    pip:
      packages: [stable-baselines3]
python3-websockets-pip:
  debian:
    pip:
      packages: [websockets]
  ubuntu:
    pip:
      packages: [websockets]
python3-protobuf-pip:
  debian:
    pip:
      packages: [protobuf]
  ubuntu:
    pip:
      packages: [protobuf]
python3-optuna-pip:
  debian:
    pip:
      packages: [optuna]
  ubuntu:
    pip:
      packages: [optuna]
python3-onnx-pip:
  debian:
    pip:
      packages: [onnx]
  ubuntu:
    pip:
      packages: [onnx]
python3-onnxruntime-pip:
  debian:
    pip:
      packages: [onnxruntime]
  ubuntu:
    pip:
      packages: [onnxruntime]
python3-gymnasium-robotics-pip:
  debian:
    pip:
      packages: [gymnasium-robotics, mujoco]
  ubuntu:
    pip:
      packages: [gymnasium-robotics, mujoco]
