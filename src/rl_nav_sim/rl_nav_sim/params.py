"""sim_node's parameters: names, defaults, descriptions, limits, and the core configs.

Kept apart from the node so the table can be checked without ROS (config/sim.yaml must
carry exactly these defaults) and turned into the core's config objects.
"""

from __future__ import annotations

import math

from rl_nav_sim.lidar import LidarConfig
from rl_nav_sim.param_table import Param, check_values
from rl_nav_sim.robot import RobotConfig
from rl_nav_sim.simulator import SimConfig

R, L, S = RobotConfig(), LidarConfig(), SimConfig()

PARAMS = [
    # world and episodes
    Param('world', 'random_obstacles', 'Built-in world name (empty_room, random_obstacles, '
          'maze, moving_obstacles, warehouse) or path to a YAML world file'),
    Param('seed', 0, 'Seed of the simulator RNG (episode seeds when a reset gives none)',
          low=0),
    Param('n_robots', 1, 'Robots simulated and stepped together; >1 puts each robot under '
          '<robot_prefix><i>/', low=1, high=64),
    Param('robot_prefix', 'robot_', 'Namespace/frame prefix of robot i when n_robots > 1'),
    Param('shared_arena', S.shared_arena, 'All robots in one world (they see and hit each '
          'other) instead of one world each'),
    Param('start_clearance', S.start_clearance, 'Free space required around sampled start '
          'and goal positions, m', low=0.0),
    Param('min_start_goal_distance', S.min_start_goal_distance, 'Minimum straight-line '
          'start-goal distance of sampled episodes, m', low=0.0),
    Param('max_start_goal_distance', 1e9, 'Maximum straight-line start-goal distance of '
          'sampled episodes, m', low=0.0),
    # stepping
    Param('mode', 'lockstep', "'lockstep': step when every robot's command for the step "
          "has arrived (or after lockstep_timeout); 'realtime': step on a timer",
          choices=('lockstep', 'realtime')),
    Param('control_period', S.control_period, 'Sim time advanced per step, s', low=1e-4,
          high=10.0),
    Param('substeps', S.substeps, 'Physics substeps per step', low=1, high=100),
    Param('real_time_factor', 1.0, "Sim seconds per wall second in 'realtime' mode",
          low=1e-3, high=1000.0),
    Param('lockstep_timeout', 0.5, "Wall seconds to wait for all commands in 'lockstep' "
          'mode before stepping anyway', low=1e-3, high=60.0),
    Param('cmd_timeout', 0.5, 'Watchdog: a robot whose last command is older than this (sim '
          's) is stopped', low=0.0),
    Param('cmd_vel_stamped', False, 'Subscribe geometry_msgs/TwistStamped instead of Twist'),
    # robot
    Param('robot_radius', R.radius, 'Robot footprint radius, m', low=0.01),
    Param('wheel_base', R.wheel_base, 'Distance between the drive wheels, m', low=0.01),
    Param('max_linear_velocity', R.max_linear_velocity, '|v| limit, m/s', low=0.0),
    Param('max_angular_velocity', R.max_angular_velocity, '|w| limit, rad/s', low=0.0),
    Param('max_wheel_speed', R.max_wheel_speed, 'Wheel rim speed limit, m/s', low=0.0),
    Param('max_linear_acceleration', R.max_linear_acceleration, 'm/s^2', low=0.0),
    Param('max_angular_acceleration', R.max_angular_acceleration, 'rad/s^2', low=0.0),
    # lidar
    Param('lidar_beams', L.beams, 'Beams per scan', low=1, high=10000),
    Param('lidar_fov', L.fov, 'Field of view, rad (2*pi = full circle), centred ahead',
          low=1e-3, high=2 * math.pi),
    Param('lidar_range_min', L.range_min, 'Minimum range, m (closer returns are -inf)',
          low=0.0),
    Param('lidar_range_max', L.range_max, 'Maximum range, m (no return is +inf)', low=0.01),
    Param('lidar_noise_std', L.noise_std, 'Gaussian range noise, m', low=0.0),
    # frames and outputs
    Param('odom_frame', 'odom', 'Odometry (world) frame id'),
    Param('base_frame', 'base_link', 'Robot base frame id'),
    Param('laser_frame', 'laser', 'Lidar frame id (at the base origin, same heading)'),
    Param('publish_tf', True, 'Publish /tf and /tf_static (when tf2_msgs is installed)'),
]


def check(values: dict) -> None:
    """ValueError naming the parameter if a value is out of its range or choices."""
    check_values(values, PARAMS)


def robot_config(v: dict) -> RobotConfig:
    return RobotConfig(radius=v['robot_radius'], wheel_base=v['wheel_base'],
                       max_linear_velocity=v['max_linear_velocity'],
                       max_angular_velocity=v['max_angular_velocity'],
                       max_wheel_speed=v['max_wheel_speed'],
                       max_linear_acceleration=v['max_linear_acceleration'],
                       max_angular_acceleration=v['max_angular_acceleration'])


def lidar_config(v: dict) -> LidarConfig:
    return LidarConfig(beams=v['lidar_beams'], fov=v['lidar_fov'],
                       range_min=v['lidar_range_min'], range_max=v['lidar_range_max'],
                       noise_std=v['lidar_noise_std'])


def sim_config(v: dict) -> SimConfig:
    return SimConfig(control_period=v['control_period'], substeps=v['substeps'],
                     shared_arena=v['shared_arena'], start_clearance=v['start_clearance'],
                     min_start_goal_distance=v['min_start_goal_distance'],
                     max_start_goal_distance=v['max_start_goal_distance'])
