# Source this file (bash) to use the rl_nav workspace:   source env.sh
# - pip set-up (make setup): activates .venv, points AMENT/CMAKE prefix paths at it;
# - real ROS 2 install: leave .venv absent and source /opt/ros/jazzy/setup.bash first;
# then sources ros_ws/install/setup.bash if the workspace has been built, and keeps DDS on
# this machine unless the caller chose otherwise.

RL_NAV_ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
export RL_NAV_ROOT

if [[ -x "$RL_NAV_ROOT/.venv/bin/python" && -z "${RL_NAV_NO_VENV:-}" ]]; then
  # shellcheck disable=SC1091
  source "$RL_NAV_ROOT/.venv/bin/activate"
  case ":${AMENT_PREFIX_PATH:-}:" in
    *":$VIRTUAL_ENV:"*) ;;
    *) export AMENT_PREFIX_PATH="$VIRTUAL_ENV${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}" ;;
  esac
  case ":${CMAKE_PREFIX_PATH:-}:" in
    *":$VIRTUAL_ENV:"*) ;;
    *) export CMAKE_PREFIX_PATH="$VIRTUAL_ENV${CMAKE_PREFIX_PATH:+:$CMAKE_PREFIX_PATH}" ;;
  esac
elif [[ -z "${ROS_DISTRO:-}" && -f /opt/ros/jazzy/setup.bash ]]; then
  # shellcheck disable=SC1091
  source /opt/ros/jazzy/setup.bash
fi

if [[ -f "$RL_NAV_ROOT/ros_ws/install/setup.bash" ]]; then
  # shellcheck disable=SC1091
  source "$RL_NAV_ROOT/ros_ws/install/setup.bash"
fi

export ROS_AUTOMATIC_DISCOVERY_RANGE="${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}"
