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

# The pip set-up has no ros2cli: put rl_nav's small `ros2` (run, topic list/echo/hz, bag
# info; scripts/ros2_shim.py) and the workspace's executables (agent_node, report, ...) on
# PATH. A real ROS 2 install keeps its own `ros2` and `ros2 run`.
if [[ -n "${VIRTUAL_ENV:-}" && "$VIRTUAL_ENV" == "$RL_NAV_ROOT/.venv" ]]; then
  for dir in "$RL_NAV_ROOT"/ros_ws/install/*/lib/rl_nav_*; do
    case ":$PATH:" in *":$dir:"*) ;; *) [[ -d "$dir" ]] && PATH="$dir:$PATH" ;; esac
  done
  case ":$PATH:" in
    *":$RL_NAV_ROOT/scripts/bin:"*) ;;
    *) command -v ros2 >/dev/null 2>&1 || PATH="$RL_NAV_ROOT/scripts/bin:$PATH" ;;
  esac
  export PATH
fi

export ROS_AUTOMATIC_DISCOVERY_RANGE="${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}"
