"""sim_node's parameters: names, defaults, descriptions, limits, and the core configs.

Kept apart from the node so the table can be checked without ROS (config/sim.yaml must
carry exactly these defaults) and turned into the core's config objects.
"""

from __future__ import annotations

from rl_nav_common.param_table import Param, check_values
from rl_nav_sim.nodes.common_params import (command_param, config_from, episode_params,
                                            frame_params, lidar_params, map_params,
                                            perturbation_params, stepping_params)
from rl_nav_sim.physics.lidar import LidarConfig
from rl_nav_sim.physics.robot import RobotConfig
from rl_nav_sim.physics.simulator import SimConfig

R, L, S = RobotConfig(), LidarConfig(), SimConfig()

PARAMS = [
    Param('world', 'random_obstacles', 'Built-in world name (empty_room, random_obstacles, '
          'maze, moving_obstacles, warehouse, office, forest, crowd; mixed: a family drawn '
          'per episode seed) or path to a YAML world file (docs/SIMULATORS.md)'),
    *episode_params(S.start_clearance, S.min_start_goal_distance),
    Param('n_robots', 1, 'Robots simulated and stepped together; >1 puts each robot under '
          '<robot_prefix><i>/', low=1, high=64),
    Param('robot_prefix', 'robot_', 'Namespace/frame prefix of robot i when n_robots > 1'),
    Param('shared_arena', S.shared_arena, 'All robots in one world (they see and hit each '
          'other) instead of one world each'),
    *stepping_params("every robot's command", 1e-4),
    Param('substeps', S.substeps, 'Physics substeps per step', low=1, high=100),
    command_param(),
    # robot
    Param('robot_radius', R.radius, 'Robot footprint radius, m', low=0.01),
    Param('wheel_base', R.wheel_base, 'Distance between the drive wheels, m', low=0.01),
    Param('max_linear_velocity', R.max_linear_velocity, '|v| limit, m/s', low=0.0),
    Param('max_angular_velocity', R.max_angular_velocity, '|w| limit, rad/s', low=0.0),
    Param('max_wheel_speed', R.max_wheel_speed, 'Wheel rim speed limit, m/s', low=0.0),
    Param('max_linear_acceleration', R.max_linear_acceleration, 'm/s^2', low=0.0),
    Param('max_angular_acceleration', R.max_angular_acceleration, 'rad/s^2', low=0.0),
    *lidar_params(L, min_beams=1),
    *map_params(),
    *perturbation_params(),
    *frame_params('base_link', 'laser', ' (at the base origin, same heading)'),
    Param('publish_tf', True, 'Publish /tf and /tf_static (when tf2_msgs is installed)'),
]


def check(values: dict) -> None:
    """ValueError naming the parameter if a value is out of its range or choices."""
    check_values(values, PARAMS)


def robot_config(v: dict) -> RobotConfig:
    return config_from(RobotConfig, v, radius='robot_radius')


def lidar_config(v: dict) -> LidarConfig:
    return config_from(LidarConfig, v, prefix='lidar_')


def sim_config(v: dict) -> SimConfig:
    return config_from(SimConfig, v)
