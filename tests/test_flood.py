"""The trainer's inbound queue cap (queue_depth) under a flood: a publisher far faster than
the trainer can take, into a trainer kept busy with large updates. The queue holds what it
may, the rest is lost and counted (sequence gaps), memory stays bounded, and once the flood
ends a normal rate is taken without loss."""

import pathlib
import time

import numpy as np
import pytest
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosharness import RosProcess, wait_for

from rl_nav_msgs.msg import TrainingStats, Transition, TransitionBatch

pytestmark = pytest.mark.ros

STREAM = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)


def rss_mb(pid: int) -> float:
    status = pathlib.Path(f'/proc/{pid}/status').read_text()
    return next(int(line.split()[1]) for line in status.splitlines()
                if line.startswith('VmRSS:')) / 1024.0


def batch(start: int, n: int = 16) -> TransitionBatch:
    obs = np.full(25, 0.5, np.float32).tolist()
    return TransitionBatch(transitions=[Transition(
        robot_id='robot_0', sequence=start + i, observation=obs, action=[0.1, -0.1],
        reward=0.0, next_observation=obs, policy_version=0, log_prob=-1.0)
        for i in range(n)])


def test_a_flood_is_held_to_queue_depth_and_counted(ros_probe, tmp_path):
    stats = []
    ros_probe.node.create_subscription(TrainingStats, 'training_stats', stats.append, STREAM)
    pub = ros_probe.node.create_publisher(TransitionBatch, 'transition_batches', STREAM)
    trainer = RosProcess('rl_nav_agent', 'trainer_node', ros_args=[
        '-p', f'run_dir:={tmp_path}', '-p', 'queue_depth:=20', '-p', 'learning_starts:=16',
        '-p', 'hidden:=[512, 512]', '-p', 'max_updates_per_tick:=8', '-p', 'stats_period:=0.5',
        '-p', 'tensorboard:=false'])
    try:
        wait_for(lambda: pub.get_subscription_count() > 0, 30.0, message='the trainer')
        pub.publish(batch(0))
        wait_for(lambda: stats and stats[-1].env_steps >= 16, 30.0, message='a first batch')
        before = rss_mb(trainer.proc.pid)
        seq = 16
        for _ in range(3000):                            # 48,000 transitions at once
            pub.publish(batch(seq))
            seq += 16
        wait_for(lambda: stats and stats[-1].env_steps + stats[-1].transitions_lost >= seq,
                 120.0, message='every flooded transition taken or counted as lost')
        flooded = stats[-1]
        assert flooded.transitions_lost > 10_000, flooded       # the cap held: most lost
        assert flooded.env_steps >= 16 * 20, flooded           # what the queue held: taken
        assert rss_mb(trainer.proc.pid) - before < 100.0
        # a rate the busy trainer keeps up with: nothing more is lost
        for _ in range(10):
            pub.publish(batch(seq))
            seq += 16
            time.sleep(0.25)            # pace the synthetic publisher
        wait_for(lambda: stats[-1].env_steps + stats[-1].transitions_lost >= seq, 60.0,
                 message='the normal-rate batches')
        assert stats[-1].transitions_lost == flooded.transitions_lost
        assert trainer.running()
    finally:
        assert trainer.stop() == 0, trainer.output()[-2000:]
