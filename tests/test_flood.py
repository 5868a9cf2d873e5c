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

pytestmark = [pytest.mark.ros, pytest.mark.alone]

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
        '-p', 'hidden:=[512, 512]', '-p', 'stats_period:=0.5',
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


def test_a_trainer_short_of_cpu_pauses_updates_instead_of_losing_transitions(ros_probe,
                                                                             tmp_path):
    """The 60-minute soak's failure: a trainer whose updates take all its time takes one
    message per tick and falls behind an agent-rate stream until queue_depth overflows.
    With max_intake_lag it stops updating while it is behind; with 0 (never) it loses. (The
    queue must hold what arrives during one tick plus max_intake_lag: here 100 batches a
    second, ticks of four large updates, 200 batches.)"""
    trainers, feeds = {}, {}
    for name, lag in (('paused', '0.3'), ('never', '0.0')):
        trainers[name] = RosProcess('rl_nav_agent', 'trainer_node', ros_args=[
            '-r', f'__ns:=/{name}', '-p', f'run_dir:={tmp_path / name}',
            '-p', f'max_intake_lag:={lag}', '-p', 'queue_depth:=200',
            '-p', 'learning_starts:=16', '-p', 'hidden:=[512, 512]',
            '-p', 'updates_per_step:=8.0',
            '-p', 'stats_period:=0.5', '-p', 'tensorboard:=false'])
        stats = []
        ros_probe.node.create_subscription(TrainingStats, f'/{name}/training_stats',
                                           stats.append, STREAM)
        feeds[name] = (ros_probe.node.create_publisher(
            TransitionBatch, f'/{name}/transition_batches', STREAM), stats)
    try:
        for pub, _ in feeds.values():
            wait_for(lambda: pub.get_subscription_count() > 0, 30.0, message='a trainer')
        # the steady state is the point: each learner made and updating before the stream
        # (on a slow machine, building a [512, 512] learner took longer than the queue holds)
        for pub, stats in feeds.values():
            pub.publish(batch(0))
            wait_for(lambda: stats and stats[-1].gradient_steps > 0, 60.0,
                     message='a learner updating')
        seq = 16
        for _ in range(600):                 # 100 batches a second, stamped as sent
            stamp = ros_probe.node.get_clock().now().to_msg()
            for pub, _ in feeds.values():
                msg = batch(seq)
                for t in msg.transitions:
                    t.header.stamp = stamp
                pub.publish(msg)
            seq += 16
            time.sleep(0.01)                 # pace the synthetic agent
        paused, never = feeds['paused'][1], feeds['never'][1]
        wait_for(lambda: paused and paused[-1].env_steps + paused[-1].transitions_lost
                 >= seq, 120.0, message='every transition taken or lost')
        assert paused[-1].transitions_lost == 0 and paused[-1].env_steps == seq, paused[-1]
        # the other is still far behind: it has already lost some
        wait_for(lambda: never and never[-1].transitions_lost > 0, 60.0,
                 message='losses without the pause')
        assert 'updates paused until it has caught up' in trainers['paused'].output()
    finally:
        codes = [t.stop() for t in trainers.values()]
    assert codes == [0, 0]
