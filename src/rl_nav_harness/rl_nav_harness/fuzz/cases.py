"""Hostile messages for every topic and service the nodes take input from (issue #13).

Each Case says which input it attacks, which node(s) read that input, what is wrong with
the message, and builds it (`make(stamp_ns)`). The harness (fuzz/harness.py) sends each
case to live nodes and checks that they survive, log why and go on.

Targets (relative to the fuzzed namespace):
  scan, odom         agent_node, planner_node (map_source scans; viz_node and recorder_node
                     read them too)
  goal_pose          agent_node, planner_node, viz_node
  policy_weights     agent_node
  transitions, transition_batches   trainer_node
  cmd_vel, reset     sim_node (under its own namespace)
"""

from __future__ import annotations

import dataclasses
import math
from typing import Callable

from geometry_msgs.msg import PoseStamped, Twist
from nav_msgs.msg import Odometry
from sensor_msgs.msg import LaserScan

from rl_nav_msgs.msg import PolicyWeights, Transition, TransitionBatch
from rl_nav_msgs.srv import ResetEpisode

BEAMS = 360
NAN, INF = math.nan, math.inf


@dataclasses.dataclass(frozen=True)
class Case:
    name: str                 # short id, unique
    target: str               # topic or service, relative to its node's namespace
    readers: tuple            # nodes expected to read it
    what: str                 # what is wrong, for the table
    make: Callable[[int], object]   # stamp_ns -> message (or service request)
    paired: bool = False      # a scan/odom case: the harness sends the other half valid
    counted: str = ''         # a TrainingStats counter the trainer must raise for it


def stamp_of(msg, stamp_ns: int):
    msg.header.stamp.sec = int(stamp_ns // 1_000_000_000)
    msg.header.stamp.nanosec = int(stamp_ns % 1_000_000_000)
    return msg


def valid_scan(stamp_ns: int, beams: int = BEAMS, value: float = 2.0) -> LaserScan:
    msg = LaserScan()
    msg.header.frame_id = 'laser'
    msg.angle_min = -math.pi
    msg.angle_increment = 2 * math.pi / beams
    msg.angle_max = msg.angle_min + msg.angle_increment * (beams - 1)
    msg.range_min, msg.range_max = 0.12, 3.5
    msg.ranges = [value] * beams
    return stamp_of(msg, stamp_ns)


def valid_odom(stamp_ns: int, x: float = 1.0, y: float = 1.0) -> Odometry:
    msg = Odometry()
    msg.header.frame_id, msg.child_frame_id = 'odom', 'base_link'
    msg.pose.pose.position.x, msg.pose.pose.position.y = x, y
    msg.pose.pose.orientation.w = 1.0
    return stamp_of(msg, stamp_ns)


def _scan(**fields):
    def make(stamp_ns):
        msg = valid_scan(stamp_ns)
        for key, value in fields.items():
            setattr(msg, key, value(msg) if callable(value) else value)
        return msg
    return make


def _odom(x=1.0, y=1.0, q=(0.0, 0.0, 0.0, 1.0), stamp=None):
    def make(stamp_ns):
        msg = valid_odom(stamp_ns if stamp is None else stamp(stamp_ns), x, y)
        o = msg.pose.pose.orientation
        o.x, o.y, o.z, o.w = q
        return msg
    return make


def real_weights(stamp_ns: int, hidden=(32, 32)) -> PolicyWeights:
    """The weights a SAC trainer of this configuration publishes (the harness's trainer
    uses hidden [32, 32]): a valid message to spoil one field of."""
    from rl_nav_agent.nodes.messages import bundle_to_msg
    from rl_nav_agent.training.learner import LearnerConfig, make_learner
    from rl_nav_common.stamps import time_msg
    learner = make_learner(LearnerConfig(hidden=hidden), 25, 2)
    return bundle_to_msg(learner.new_policy_version(), time_msg(stamp_ns))


def weights(spoil):
    def make(stamp_ns):
        msg = real_weights(stamp_ns)
        msg.version = 10**6
        spoil(msg)
        return msg
    return make


def _wrong_shape(msg):
    msg.tensors[0].shape = list(reversed(msg.tensors[0].shape))
    msg.tensors[0].shape[0] += 1


def _billion(msg):
    msg.tensors[0].shape = [100_000, 10_000]


def _nan(msg):
    msg.tensors[0].data = [NAN] * len(msg.tensors[0].data)


def _algorithm(msg):
    msg.algorithm = 'alphago'


def _jump(msg):
    msg.version = 2**31
    msg.observation_dim = 7


def transition(obs=25, act=2, reward=0.0, fill=0.5, sequence=1):
    def make(stamp_ns):
        msg = Transition()
        msg.header.stamp.sec = int(stamp_ns // 1_000_000_000)
        msg.robot_id = 'fuzzer'
        msg.episode_id, msg.step = 1, sequence
        msg.sequence = sequence
        msg.observation = [fill] * obs
        msg.next_observation = [fill] * obs
        msg.action = [0.0] * act
        msg.reward = reward
        msg.policy_version = 0
        msg.log_prob = 0.0
        return msg
    return make


def batch(count: int, **kwargs):
    one = transition(**kwargs)

    def make(stamp_ns):
        msg = TransitionBatch()
        msg.transitions = [one(stamp_ns) for _ in range(count)]
        return msg
    return make


def twist(v, w):
    def make(_):
        msg = Twist()
        msg.linear.x, msg.angular.z = v, w
        return msg
    return make


def reset(**fields):
    def make(_):
        request = ResetEpisode.Request()
        for key, value in fields.items():
            if key in ('start', 'goal'):
                target = getattr(request, key)
                for k, v in value.items():
                    setattr(target, k, v)
            else:
                setattr(request, key, value)
        return request
    return make


SCAN_READERS = ('agent', 'viz', 'planner')


def goal(x: float, y: float):
    def make(stamp_ns):
        msg = PoseStamped()
        msg.header.frame_id = 'odom'
        msg.pose.position.x, msg.pose.position.y = x, y
        msg.pose.orientation.w = 1.0
        return stamp_of(msg, stamp_ns)
    return make


CASES = [
    # LaserScan
    Case('scan_increment_zero', 'scan', SCAN_READERS, 'angle_increment 0',
         _scan(angle_increment=0.0), paired=True),
    Case('scan_increment_negative', 'scan', SCAN_READERS, 'angle_increment < 0',
         _scan(angle_increment=-0.01), paired=True),
    Case('scan_increment_nan', 'scan', SCAN_READERS, 'angle_increment NaN',
         _scan(angle_increment=NAN), paired=True),
    Case('scan_angle_max_inconsistent', 'scan', SCAN_READERS,
         'angle_max inconsistent with the beam count', _scan(angle_max=0.5), paired=True),
    Case('scan_zero_beams', 'scan', SCAN_READERS, '0 beams', _scan(ranges=[]), paired=True),
    Case('scan_million_beams', 'scan', ('agent',), '10^6 beams (4 MB; viz_node and '
         'planner_node read scans best-effort, which may drop a message this big)',
         _scan(ranges=[2.0] * 1_000_000, angle_increment=2 * math.pi / 1_000_000),
         paired=True),
    Case('scan_all_nan', 'scan', SCAN_READERS, 'ranges all NaN', _scan(ranges=[NAN] * BEAMS),
         paired=True),
    Case('scan_all_minus_inf', 'scan', ('agent',), 'ranges all -inf',
         _scan(ranges=[-INF] * BEAMS), paired=True),
    Case('scan_huge', 'scan', SCAN_READERS, 'ranges 1e30', _scan(ranges=[1e30] * BEAMS),
         paired=True),
    Case('scan_intensities_length', 'scan', ('agent',), 'intensities of another length',
         _scan(intensities=[1.0] * 7), paired=True),
    # Odometry
    Case('odom_nan_pose', 'odom', SCAN_READERS, 'NaN position', _odom(x=NAN), paired=True),
    Case('odom_inf_pose', 'odom', SCAN_READERS, 'infinite position', _odom(y=INF),
         paired=True),
    Case('odom_zero_quaternion', 'odom', SCAN_READERS, 'zero quaternion',
         _odom(q=(0.0, 0.0, 0.0, 0.0)), paired=True),
    Case('odom_non_unit_quaternion', 'odom', ('agent',), 'non-unit quaternion (norm 7)',
         _odom(q=(0.0, 0.0, 7.0, 0.0)), paired=True),
    Case('odom_nan_quaternion', 'odom', SCAN_READERS, 'NaN quaternion',
         _odom(q=(NAN, 0.0, 0.0, 1.0)), paired=True),
    Case('odom_stamp_future', 'odom', ('agent',), 'stamp 10^9 s in the future',
         _odom(stamp=lambda ns: ns + 10**18)),
    Case('odom_stamp_zero', 'odom', ('agent',), 'stamp 0', _odom(stamp=lambda ns: 0)),
    Case('odom_time_backwards', 'odom', ('agent',), 'stamp 5 s back in time',
         _odom(stamp=lambda ns: max(ns - 5 * 10**9, 1))),
    # goals
    Case('goal_nan', 'goal_pose', ('agent', 'planner', 'viz'), 'NaN position',
         goal(NAN, 1.0)),
    Case('goal_inf', 'goal_pose', ('agent', 'planner', 'viz'), 'infinite position',
         goal(3.0, -INF)),
    # PolicyWeights (from a real trainer's message, one field spoilt)
    Case('weights_wrong_shapes', 'policy_weights', ('agent',), 'a tensor of the wrong shape',
         weights(_wrong_shape)),
    Case('weights_billion_claim', 'policy_weights', ('agent',),
         'a tensor claiming 10^9 elements', weights(_billion)),
    Case('weights_nan', 'policy_weights', ('agent',), 'NaN weights', weights(_nan)),
    Case('weights_unknown_algorithm', 'policy_weights', ('agent',), 'unknown algorithm',
         weights(_algorithm)),
    Case('weights_version_jump', 'policy_weights', ('agent',),
         'a version jump to 2^31 for another observation size', weights(_jump)),
    # Transition / TransitionBatch
    Case('transition_nan_reward', 'transitions', ('trainer',), 'NaN reward',
         transition(reward=NAN)),
    Case('transition_inf_observation', 'transitions', ('trainer',), 'inf in the observation',
         transition(fill=INF)),
    Case('transition_wrong_obs_size', 'transitions', ('trainer',),
         'observation of 7 values (the learner has 25)', transition(obs=7)),
    Case('batch_nan_reward', 'transition_batches', ('trainer',),
         'a batch of 16 with NaN rewards', batch(16, reward=NAN)),
    Case('batch_huge', 'transition_batches', ('trainer',), '10^5 transitions in one batch',
         batch(100_000, sequence=7), counted='batches_dropped'),
    # the simulator's inputs
    Case('cmd_vel_nan', 'cmd_vel', ('sim',), 'NaN velocity', twist(NAN, 0.0)),
    Case('cmd_vel_inf', 'cmd_vel', ('sim',), 'infinite turn rate', twist(0.0, INF)),
    Case('cmd_vel_huge', 'cmd_vel', ('sim',), 'linear.x 1e30', twist(1e30, 0.0)),
    Case('reset_unknown_world', 'reset', ('sim',), 'an unknown world',
         reset(world='no_such_world')),
    Case('reset_nan_start', 'reset', ('sim',), 'NaN start', reset(
        use_start=True, start={'x': NAN, 'y': 1.0, 'theta': 0.0})),
    Case('reset_start_outside', 'reset', ('sim',), 'start outside the room', reset(
        use_start=True, start={'x': 1e6, 'y': -1e6, 'theta': 0.0})),
    Case('reset_extreme_seed', 'reset', ('sim',), 'seed 2^64 - 1', reset(
        use_seed=True, seed=2**64 - 1)),
]
