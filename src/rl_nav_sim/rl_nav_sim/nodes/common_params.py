"""Parameter entries both simulator nodes declare alike (each table adds its own)."""

from __future__ import annotations

import dataclasses
import math

from rl_nav_common.param_table import Param


def episode_params(start_clearance: float, min_distance: float) -> list[Param]:
    return [
        Param('seed', 0, 'Seed of the simulator RNG (episode seeds when a reset gives none)',
              low=0),
        Param('start_clearance', start_clearance, 'Free space required around sampled '
              'start and goal positions, m', low=0.0),
        Param('min_start_goal_distance', min_distance, 'Minimum straight-line start-goal '
              'distance of sampled episodes, m', low=0.0),
        Param('max_start_goal_distance', 1e9, 'Maximum straight-line start-goal distance '
              'of sampled episodes, m', low=0.0),
    ]


def stepping_params(what: str, min_period: float) -> list[Param]:
    """what: the condition of a lockstep step ('every robot's command', 'a command')."""
    return [
        Param('mode', 'lockstep', f"'lockstep': step when {what} for the step has arrived "
              "(or after lockstep_timeout); 'realtime': step on a wall-clock timer",
              choices=('lockstep', 'realtime')),
        Param('control_period', 0.1, 'Sim time advanced per step, s', low=min_period,
              high=10.0),
        Param('real_time_factor', 1.0, "Sim seconds per wall second in 'realtime' mode",
              low=1e-3, high=1000.0),
        Param('lockstep_timeout', 0.5, f"Wall seconds to wait for {what} in 'lockstep' "
              'mode before stepping anyway', low=1e-3, high=60.0),
        Param('cmd_timeout', 0.5, 'Watchdog: a robot whose last command is older than '
              'this (sim s) is stopped', low=0.0),
        Param('warn_period', 5.0, 'Seconds between warnings of one kind about bad input '
              '(non-finite or grossly out-of-range commands), per robot', low=0.0),
    ]


def lidar_params(lidar, min_beams: int) -> list[Param]:
    """lidar: the core's lidar config, whose fields give the defaults."""
    return [
        Param('lidar_beams', lidar.beams, 'Beams per scan', low=min_beams, high=10000),
        Param('lidar_fov', lidar.fov, 'Field of view, rad (2*pi = full circle), centred '
              'ahead', low=1e-3, high=2 * math.pi),
        Param('lidar_range_min', lidar.range_min, 'Minimum range, m (closer returns are '
              '-inf)', low=0.0),
        Param('lidar_range_max', lidar.range_max, 'Maximum range, m (no return is +inf)',
              low=0.01),
        Param('lidar_noise_std', lidar.noise_std, 'Gaussian range noise, m', low=0.0),
    ]


def frame_params(base: str, laser: str, laser_note: str) -> list[Param]:
    return [
        Param('odom_frame', 'odom', 'Odometry (world) frame id'),
        Param('base_frame', base, 'Robot base frame id'),
        Param('laser_frame', laser, f'Lidar frame id{laser_note}'),
    ]


def config_from(cls, values: dict, prefix: str = '', **names):
    """A core config dataclass from parameter values: each field from the parameter
    prefix + field name, or the name given (field='parameter'); fields without a parameter
    keep their defaults."""
    kwargs = {}
    for f in dataclasses.fields(cls):
        key = names.get(f.name, prefix + f.name)
        if key in values:
            kwargs[f.name] = values[key]
    return cls(**kwargs)


def map_params() -> list[Param]:
    return [
        Param('publish_map', True, 'Publish each robot\'s room as nav_msgs/OccupancyGrid on '
              'map (transient local; at start and at each reset that changes the room), for '
              'planner_node and viewers such as viz_node'),
        Param('map_resolution', 0.05, 'Cell size of the map, m', low=0.01, high=1.0),
    ]


CMD_VEL_TYPES = ('twist', 'twist_stamped')


def command_param() -> Param:
    return Param('cmd_vel_type', 'twist', "Message type of cmd_vel: 'twist' "
                 "(geometry_msgs/Twist) or 'twist_stamped' (geometry_msgs/TwistStamped, as "
                 'Nav2 and many drivers take on Jazzy)', choices=CMD_VEL_TYPES)


def perturbation_params() -> list[Param]:
    """The deviations of a real robot from the clean simulator (rl_nav_sim/perturbation.py),
    all off by default; docs/ROBUSTNESS.md."""
    return [
        Param('lidar_noise_fraction', 0.0, 'Range noise proportional to the range: Gaussian '
              'std per m of range (on top of lidar_noise_std)', low=0.0, high=1.0),
        Param('lidar_dropout', 0.0, 'Fraction of beams lost each scan, reading NaN, +inf or '
              '0 (a third each)', low=0.0, high=1.0),
        Param('lidar_yaw_error', 0.0, 'The lidar is mounted this far (rad, counter-clockwise) '
              'off the heading its frame states', low=-math.pi, high=math.pi),
        Param('lidar_offset_error', [0.0, 0.0], 'The lidar sits this far (ahead, left; m) from '
              'where its frame states', length=2),
        Param('command_latency', 0, 'Control steps a command waits before the wheels get it '
              '(the robot stands still until the first one arrives)', low=0, high=10),
        Param('period_jitter', 0.0, 'Each step the robot moves for control_period x U(1 - j, '
              '1 + j) of sim time, the clock advancing one control_period', low=0.0, high=0.9),
        Param('odom_lag', 0, 'Odometry carries the values of this many steps before the scan '
              'of its stamp', low=0, high=10),
        Param('acceleration_limit', 0.0, 'Limit on the change of the linear velocity the '
              'wheels get, m/s^2, both ways (0 = none)', low=0.0),
        Param('wheel_slip', 0.0, 'Each step the wheels give the commanded v, w times U(1 - '
              'slip, 1)', low=0.0, high=1.0),
        Param('odom_drift_heading', 0.0, "Odometry's heading error growing per m travelled, "
              'rad/m (reset at each episode start)', low=-1.0, high=1.0),
        Param('odom_drift_scale', 0.0, "Odometry's distance error: it reports the distance "
              'travelled times (1 + this)', low=-0.5, high=0.5),
        Param('randomise_perturbations', False, 'Domain randomisation for training: each '
              'episode draws every perturbation above between none and its value (either '
              'sign for the mounting and drift errors; docs/ROBUSTNESS.md)'),
    ]
