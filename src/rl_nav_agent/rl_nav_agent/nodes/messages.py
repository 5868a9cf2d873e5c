"""Conversions between rl_nav_msgs messages and the cores' plain types (no logic)."""

from __future__ import annotations

import array

import numpy as np

from rl_nav_common.stamps import stamp_ns
from rl_nav_msgs.msg import EpisodeResult, PolicyWeights, Tensor, TrainingStats, Transition
from rl_nav_agent.core.inputs import map_problem
from rl_nav_agent.core.observation import yaw_from_quaternion
from rl_nav_agent.core.session import Step
from rl_nav_agent.core.task import collided_from_scan
from rl_nav_agent.core.weights import PolicyBundle, tensor_from_flat


def float_array(values) -> array.array:
    out = array.array('f')
    out.frombytes(np.ascontiguousarray(values, dtype=np.float32).tobytes())
    return out


def grid_problem(msg) -> str | None:
    """core/inputs.map_problem of a nav_msgs/OccupancyGrid."""
    info = msg.info
    return map_problem(info.resolution, info.width, info.height, len(msg.data),
                       (info.origin.position.x, info.origin.position.y))


def bundle_to_msg(bundle: PolicyBundle, stamp, trainer_id: str = '') -> PolicyWeights:
    msg = PolicyWeights()
    msg.header.stamp = stamp
    msg.version = int(bundle.version)
    msg.algorithm = bundle.algorithm
    msg.network = bundle.network
    msg.observation_dim = int(bundle.obs_dim)
    msg.action_dim = int(bundle.act_dim)
    msg.gradient_steps = int(bundle.gradient_steps)
    msg.env_steps = int(bundle.env_steps)
    msg.tensors = [Tensor(name=name, shape=[int(s) for s in data.shape],
                          data=float_array(data.ravel())) for name, data in bundle.tensors.items()]
    if bundle.obs_mean is not None:
        msg.observation_mean = float_array(bundle.obs_mean)
        msg.observation_var = float_array(bundle.obs_var)
    msg.observation_clip = float(bundle.obs_clip)
    msg.observation_layout = bundle.observation_layout
    msg.trainer_id = trainer_id
    return msg


def msg_to_bundle(msg: PolicyWeights) -> PolicyBundle:
    """WeightsError if a tensor's data does not fit its shape."""
    tensors = {t.name: tensor_from_flat(t.name, t.shape, t.data) for t in msg.tensors}
    mean = np.asarray(msg.observation_mean, np.float32) if len(msg.observation_mean) else None
    var = np.asarray(msg.observation_var, np.float32) if len(msg.observation_var) else None
    return PolicyBundle(msg.version, msg.algorithm, msg.network, msg.observation_dim,
                        msg.action_dim, tensors, mean, var, msg.observation_clip,
                        msg.gradient_steps, msg.env_steps, msg.observation_layout)


def transition_msg(robot_id: str, sequence: int, tr, stamp, publisher_id: str = '',
                   layout: str = '', reward_layout: str = '') -> Transition:
    msg = Transition()
    msg.header.stamp = stamp
    msg.robot_id = robot_id
    msg.publisher_id = publisher_id
    msg.observation_layout = layout
    msg.reward_layout = reward_layout
    msg.episode_id = int(tr.episode_id)
    msg.step = int(tr.step)
    msg.sequence = int(sequence)
    msg.observation = float_array(tr.observation)
    msg.action = float_array(tr.action)
    msg.reward = float(tr.reward)
    msg.next_observation = float_array(tr.next_observation)
    msg.terminated = bool(tr.terminated)
    msg.truncated = bool(tr.truncated)
    msg.policy_version = int(tr.policy_version)
    msg.log_prob = float(tr.log_prob)
    msg.value = float(tr.value)
    msg.pose = [float(v) for v in tr.pose]
    msg.next_pose = [float(v) for v in tr.next_pose]
    msg.goal = [float(v) for v in tr.goal]
    return msg


def step_from_msgs(entry: dict, collision_distance: float) -> Step:
    """A synchronised {'scan', 'odom'[, 'contact']} as the session's Step; without a
    contact message, a range below collision_distance counts as a collision."""
    scan, odom = entry['scan'], entry['odom']
    q = odom.pose.pose.orientation
    pose = (odom.pose.pose.position.x, odom.pose.pose.position.y,
            yaw_from_quaternion(q.x, q.y, q.z, q.w))
    if 'contact' in entry:
        contact = bool(entry['contact'].in_contact)
    else:
        contact = collided_from_scan(scan.ranges, scan.range_min, collision_distance)
    return Step(stamp_ns(scan.header.stamp), pose,
                {'ranges': scan.ranges, 'angle_min': scan.angle_min,
                 'angle_increment': scan.angle_increment, 'range_min': scan.range_min,
                 'range_max': scan.range_max}, contact)


def episode_result_msg(summary, robot_id: str, stamp, deterministic: bool,
                       world_seed: int) -> EpisodeResult:
    msg = EpisodeResult()
    msg.header.stamp = stamp
    msg.robot_id = robot_id
    msg.episode_id = summary.episode_id
    msg.outcome = summary.outcome
    msg.steps = summary.steps
    msg.episode_return = float(summary.episode_return)
    msg.path_length = float(summary.path_length)
    msg.start_goal_distance = float(summary.start_goal_distance)
    msg.sim_duration.sec, msg.sim_duration.nanosec = divmod(summary.duration_ns,
                                                            1_000_000_000)
    msg.policy_version = summary.policy_version
    msg.deterministic = deterministic
    msg.world_seed = int(world_seed or 0)
    return msg


def stats_msg(intake, row: dict, stamp, dropped: int) -> TrainingStats:
    """The TrainingStats of a trainer's intake (training/intake.py), its stats row and the
    transitions dropped so far."""
    learner = intake.learner
    msg = TrainingStats()
    msg.header.stamp = stamp
    msg.algorithm = learner.cfg.algorithm
    msg.policy_version = learner.version
    msg.gradient_steps = learner.updates
    msg.env_steps = learner.env_steps
    msg.transitions_lost = learner.sequences.lost
    msg.transitions_dropped = int(dropped)
    msg.batches_dropped = intake.dropped_batches
    msg.buffer_size = len(learner.buffer)
    msg.episodes = intake.episodes
    msg.success_rate = float(row['success_rate'])
    msg.collision_rate = float(row['collision_rate'])
    msg.mean_return = float(row['mean_return'])
    msg.updates_per_second = float(learner.updates_per_second)
    rows = learner.sequences.by_publisher()
    msg.publishers = [r[0] for r in rows]
    msg.publisher_transitions = [int(r[1]) for r in rows]
    msg.publisher_lost = [int(r[2]) for r in rows]
    msg.publisher_last_seen = [float(r[3]) for r in rows]
    msg.loss_names = list(learner.last_stats)
    msg.loss_values = [float(v) for v in learner.last_stats.values()]
    return msg
