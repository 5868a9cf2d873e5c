"""Who sent what (training/publishers.py, the trainer's intake, the agent's weights check):
streams per (publisher, robot), per-publisher counts in TrainingStats, one observation
layout per run, and weights that name their trainer and layout."""

from types import SimpleNamespace

import numpy as np
import pytest
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rosharness import RosProcess, wait_for

from rl_nav_agent.core.observation import ObservationConfig
from rl_nav_agent.core.policy import Policy
from rl_nav_agent.core.policy_file import load_policy, save_policy
from rl_nav_agent.core.weights import WeightsError
from rl_nav_agent.training.learner import LearnerConfig, make_learner
from rl_nav_agent.training.publishers import SequenceTracker, publisher_of, stream_key
from rl_nav_msgs.msg import PolicyWeights, TrainingStats, Transition, TransitionBatch

STREAM = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
LAYOUT = ObservationConfig().layout


def record(publisher: str, seq: int, robot: str = 'robot_0', dim: int = 25):
    rng = np.random.default_rng(seq)
    return SimpleNamespace(publisher_id=publisher, robot_id=robot, sequence=seq,
                           observation=rng.normal(size=dim), action=[0.1, -0.2],
                           reward=0.5, next_observation=rng.normal(size=dim),
                           terminated=False, truncated=False, policy_version=0,
                           log_prob=float('nan'), episode_id=0)


def test_streams_are_kept_apart_per_publisher_and_counted_per_publisher():
    assert stream_key('actor1/agent', 'robot_0') != stream_key('actor2/agent', 'robot_0')
    assert publisher_of(stream_key('actor1/agent', 'robot_0')) == 'actor1/agent'
    assert stream_key('', 'robot_0') == 'robot_0'           # bags from before the field
    now = [100.0]
    tracker = SequenceTracker(clock=lambda: now[0])
    for s in (0, 1, 2):
        tracker.see(stream_key('a', 'r0'), s)
        tracker.see(stream_key('a', 'r1'), s)
    now[0] = 103.0
    for s in (0, 1, 5):
        tracker.see(stream_key('b', 'r0'), s)
    now[0] = 104.0
    assert tracker.lost == 3 and tracker.restarts == 0
    assert tracker.by_publisher() == [('a', 6, 0, 4.0), ('b', 3, 3, 1.0)]


def test_two_hosts_with_the_same_robot_name_are_not_a_gap_or_one_chain():
    """Two actor hosts each call their robot robot_0: keyed by robot alone, their
    interleaved sequences would look like restarts and gaps, and n-step returns would
    chain one host's steps onto the other's."""
    learner = make_learner(LearnerConfig(hidden=(8,), n_step=3, learning_starts=10**6), 25, 2)
    batch = [record(host, s) for s in range(20) for host in ('actor1/agent', 'actor2/agent')]
    assert learner.take(batch) == 0
    assert learner.sequences.lost == 0 and learner.sequences.restarts == 0
    assert learner.env_steps == 40
    streams = {stream_key('actor1/agent', 'robot_0'), stream_key('actor2/agent', 'robot_0')}
    assert {k[1] for k in learner.nstep} == streams


def test_an_agent_refuses_weights_of_another_observation_layout(tmp_path):
    cfg = ObservationConfig()
    learner = make_learner(LearnerConfig(hidden=(8,)), cfg.dim, 2)
    learner.observation_layout = ObservationConfig(sectors=21).layout
    other = learner.new_policy_version()          # 26 inputs would fail on size; 25 do not
    policy = Policy(cfg.dim, 2)
    policy.layout = cfg.layout
    with pytest.raises(WeightsError, match='observation layout'):
        policy.load(other)
    assert policy.version == 0 and policy.actor is None          # kept what it had
    learner.observation_layout = cfg.layout
    policy.load(learner.new_policy_version())
    assert policy.version == 2
    unknown = learner.new_policy_version()
    unknown.observation_layout = ''               # older trainers and files: size checked only
    policy.load(unknown)
    path = save_policy(learner.new_policy_version(), tmp_path / 'p.npz')
    assert load_policy(path)[0].observation_layout == cfg.layout


def batch(publisher: str, start: int, n: int, layout: str = LAYOUT,
          dim: int = 25) -> TransitionBatch:
    msg = TransitionBatch()
    for i in range(start, start + n):
        msg.transitions.append(Transition(
            robot_id='robot_0', publisher_id=publisher, observation_layout=layout,
            sequence=i, observation=[0.1] * dim, action=[0.0, 0.0], reward=0.5,
            next_observation=[0.2] * dim, policy_version=0, log_prob=-1.0))
    return msg


def small_trainer(node, tmp_path, *params) -> RosProcess:
    """A trainer_node with tiny networks and frequent statistics, once it listens."""
    trainer = RosProcess('rl_nav_agent', 'trainer_node', ros_args=[
        '-p', f'run_dir:={tmp_path}', '-p', 'hidden:=[8]', '-p', 'learning_starts:=10',
        '-p', 'batch_size:=8', '-p', 'stats_period:=0.3', '-p', 'tensorboard:=false',
        *params])
    try:
        wait_for(lambda: node.count_subscribers('transition_batches') >= 1, 30.0,
                 message='the trainer')
    except AssertionError:
        trainer.stop()
        raise
    return trainer


@pytest.mark.ros
def test_trainer_counts_each_publisher_and_keeps_one_layout(ros_probe, tmp_path):
    node = ros_probe.node
    stats, weights = [], []
    node.create_subscription(TrainingStats, 'training_stats', stats.append, STREAM)
    node.create_subscription(PolicyWeights, 'policy_weights', weights.append, LATCHED)
    pub = node.create_publisher(TransitionBatch, 'transition_batches', STREAM)
    trainer = small_trainer(node, tmp_path, '-p', 'publish_every:=5')
    try:
        pub.publish(batch('hostA/agent', 0, 30))
        pub.publish(batch('hostB/agent', 0, 10))
        pub.publish(batch('hostB/agent', 15, 10))          # 5 lost from host B only
        pub.publish(batch('hostC/agent', 0, 20, layout='s21r3.5g10f6.2832t0'))
        # host C's batch may be taken a tick after the others: wait for statistics that
        # have seen all four batches (every transition either counted or dropped)
        got = wait_for(lambda: [s for s in list(stats) if len(s.publishers) >= 2
                                and s.env_steps + s.transitions_dropped >= 70], 30.0,
                       message='all four batches taken')
        s = got[-1]
        assert list(s.publishers) == ['hostA/agent', 'hostB/agent']
        assert list(s.publisher_transitions) == [30, 20]
        assert list(s.publisher_lost) == [0, 5] and s.transitions_lost == 5
        assert s.env_steps == 50 and s.transitions_dropped >= 20   # host C's other layout
        w = wait_for(lambda: list(weights), 30.0, message='policy weights')[-1]
        assert w.observation_layout == LAYOUT and w.trainer_id.endswith('/trainer')
    finally:
        assert trainer.stop() == 0
    assert "of observation layout 's21r3.5g10f6.2832t0'" in trainer.output()
