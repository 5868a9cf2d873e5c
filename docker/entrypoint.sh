#!/usr/bin/env bash
# Source ROS and the rl_nav workspace, then run the given command (e.g. ros2 run ...).
set -e
# shellcheck disable=SC1091
source /opt/ros/jazzy/setup.bash
# shellcheck disable=SC1091
source /rl_nav/ros_ws/install/setup.bash
exec "$@"
