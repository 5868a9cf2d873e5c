"""kinematic_sim's parameters (config/kinematic_sim.yaml must carry exactly these defaults)
and the core configs built from them."""

from __future__ import annotations

import math

from rl_nav_sim.kinematic import KinematicConfig
from rl_nav_sim.param_table import Param, check_values
from rl_nav_sim.ray_lidar import RayLidarConfig

K, L = KinematicConfig(), RayLidarConfig()

PARAMS = [
    Param('world', 'random_obstacles', 'Built-in world name or path to a YAML world file '
          '(the same worlds as sim_node)'),
    Param('seed', 0, 'Seed of the simulator RNG (episode seeds when a reset gives none)',
          low=0),
    Param('start_clearance', K.start_clearance, 'Free space required around sampled start '
          'and goal positions, m', low=0.0),
    Param('min_start_goal_distance', K.min_start_goal_distance, 'Minimum straight-line '
          'start-goal distance of sampled episodes, m', low=0.0),
    Param('max_start_goal_distance', 1e9, 'Maximum straight-line start-goal distance of '
          'sampled episodes, m', low=0.0),
    Param('mode', 'lockstep', "'lockstep': step when a command arrives (or after "
          "lockstep_timeout); 'realtime': step on a wall-clock timer",
          choices=('lockstep', 'realtime')),
    Param('control_period', K.control_period, 'Sim time advanced per step, s', low=1e-3,
          high=10.0),
    Param('real_time_factor', 1.0, "Sim seconds per wall second in 'realtime' mode",
          low=1e-3, high=1000.0),
    Param('lockstep_timeout', 0.5, "Wall seconds to wait for a command in 'lockstep' mode "
          'before stepping anyway', low=1e-3, high=60.0),
    Param('cmd_timeout', 0.5, 'Watchdog: a command older than this (sim s) is replaced by '
          'zero velocity', low=0.0),
    Param('robot_radius', K.radius, 'Robot footprint radius, m', low=0.01),
    Param('max_linear_velocity', K.max_linear_velocity, '|v| limit, m/s', low=0.0),
    Param('max_angular_velocity', K.max_angular_velocity, '|w| limit, rad/s', low=0.0),
    Param('velocity_time_constant', K.velocity_time_constant, 'First-order lag of the body '
          'velocity behind the command, s (0 = instant)', low=0.0, high=10.0),
    Param('max_move', K.max_move, 'Collision-check resolution along a step, m', low=1e-4,
          high=1.0),
    Param('lidar_beams', L.beams, 'Beams per scan', low=2, high=10000),
    Param('lidar_fov', L.fov, 'Field of view, rad (2*pi = full circle), centred ahead',
          low=1e-3, high=2 * math.pi),
    Param('lidar_range_min', L.range_min, 'Minimum range, m (closer returns are -inf)',
          low=0.0),
    Param('lidar_range_max', L.range_max, 'Maximum range, m (no return is +inf)', low=0.01),
    Param('lidar_noise_std', L.noise_std, 'Gaussian range noise, m', low=0.0),
    Param('lidar_x_offset', L.x_offset, 'Laser position ahead of the base origin, m (also '
          'the base -> laser transform)', low=-1.0, high=1.0),
    Param('sensor_qos', 'reliable', "QoS of scan and odom: 'reliable' (depth 10) or "
          "'best_effort' (ROS sensor-data QoS, as many drivers publish)",
          choices=('reliable', 'best_effort')),
    Param('publish_contact', False, 'Also publish rl_nav_msgs/Contact on `contact` (an '
          'optional part of the contract; without it the agent detects collisions from '
          'the scan)'),
    Param('odom_frame', 'odom', 'Odometry (world) frame id'),
    Param('base_frame', 'base_footprint', 'Robot base frame id'),
    Param('laser_frame', 'base_scan', 'Lidar frame id'),
]


def check(values: dict) -> None:
    check_values(values, PARAMS)


def kinematic_config(v: dict) -> KinematicConfig:
    return KinematicConfig(control_period=v['control_period'], radius=v['robot_radius'],
                           max_linear_velocity=v['max_linear_velocity'],
                           max_angular_velocity=v['max_angular_velocity'],
                           velocity_time_constant=v['velocity_time_constant'],
                           max_move=v['max_move'], start_clearance=v['start_clearance'],
                           min_start_goal_distance=v['min_start_goal_distance'],
                           max_start_goal_distance=v['max_start_goal_distance'])


def lidar_config(v: dict) -> RayLidarConfig:
    return RayLidarConfig(beams=v['lidar_beams'], fov=v['lidar_fov'],
                          range_min=v['lidar_range_min'], range_max=v['lidar_range_max'],
                          noise_std=v['lidar_noise_std'], x_offset=v['lidar_x_offset'])
