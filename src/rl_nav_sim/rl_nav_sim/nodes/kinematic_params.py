"""kinematic_sim's parameters (config/kinematic_sim.yaml must carry exactly these defaults)
and the core configs built from them."""

from __future__ import annotations

from rl_nav_common.param_table import Param, check_values
from rl_nav_sim.kinematic.ray_lidar import RayLidarConfig
from rl_nav_sim.kinematic.simulator import KinematicConfig
from rl_nav_sim.nodes.common_params import (command_param, config_from, episode_params,
                                            frame_params, lidar_params, map_params,
                                            perturbation_params, stepping_params)

K, L = KinematicConfig(), RayLidarConfig()

PARAMS = [
    Param('world', 'random_obstacles', 'Built-in world name or path to a YAML world file '
          '(the same worlds as sim_node)'),
    *episode_params(K.start_clearance, K.min_start_goal_distance),
    *stepping_params('a command', 1e-3),
    Param('robot_radius', K.radius, 'Robot footprint radius, m', low=0.01),
    Param('max_linear_velocity', K.max_linear_velocity, '|v| limit, m/s', low=0.0),
    Param('max_angular_velocity', K.max_angular_velocity, '|w| limit, rad/s', low=0.0),
    Param('velocity_time_constant', K.velocity_time_constant, 'First-order lag of the body '
          'velocity behind the command, s (0 = instant)', low=0.0, high=10.0),
    Param('max_move', K.max_move, 'Collision-check resolution along a step, m', low=1e-4,
          high=1.0),
    *lidar_params(L, min_beams=2),
    *map_params(),
    *perturbation_params(),
    Param('lidar_x_offset', L.x_offset, 'Laser position ahead of the base origin, m (also '
          'the base -> laser transform)', low=-1.0, high=1.0),
    Param('sensor_qos', 'reliable', "QoS of scan and odom: 'reliable' (depth 10) or "
          "'best_effort' (ROS sensor-data QoS, as many drivers publish)",
          choices=('reliable', 'best_effort')),
    command_param(),
    Param('publish_contact', False, 'Also publish rl_nav_msgs/Contact on `contact` (an '
          'optional part of the contract; without it the agent detects collisions from '
          'the scan)'),
    *frame_params('base_footprint', 'base_scan', ''),
]


def check(values: dict) -> None:
    check_values(values, PARAMS)


def kinematic_config(v: dict) -> KinematicConfig:
    return config_from(KinematicConfig, v, radius='robot_radius')


def lidar_config(v: dict) -> RayLidarConfig:
    return config_from(RayLidarConfig, v, prefix='lidar_')
