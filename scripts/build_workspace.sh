#!/usr/bin/env bash
# colcon build of ros_ws/ against whatever ROS environment is sourced (env.sh does it).
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$ROOT/ros_ws"
PY=$(command -v python3)
colcon --log-base log build \
  --cmake-args -DBUILD_TESTING=OFF -DPython3_EXECUTABLE="$PY" \
  "$@"
