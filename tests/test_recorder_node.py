"""recorder_node recording real nodes: contents match what was published; SIGINT and
SIGKILL mid-run leave readable bags; replay fills a buffer with the recorded transitions."""

import os
import signal

import pytest
import yaml
from mcap.reader import make_reader
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosharness import RosProcess, wait_for

from rl_nav_agent.core.observation import ObservationConfig
from rl_nav_msgs.msg import EpisodeResult, TransitionBatch

pytestmark = pytest.mark.ros
STREAM = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)


def split_dirs(root):
    return sorted((p for p in root.iterdir() if p.is_dir()),
                  key=lambda p: int(p.name.rsplit('_', 1)[1])) if root.exists() else []


@pytest.fixture
def world(ros_processes):
    ros_processes('rl_nav_sim', 'sim_node', ros_args=['-p', 'world:=empty_room'])
    ros_processes('rl_nav_agent', 'agent_node', ros_args=['-p', 'max_steps:=40'])


def test_recording_matches_what_was_published(world, ros_probe, tmp_path):
    from rl_nav_agent.bags.replay import fill_replay_buffer, iter_messages, iter_transitions
    from rl_nav_agent.algorithms.replay_buffer import ReplayBuffer
    results, batches = [], []
    ros_probe.node.create_subscription(EpisodeResult, 'episode_results', results.append,
                                       STREAM)
    ros_probe.node.create_subscription(TransitionBatch, 'transition_batches',
                                       batches.append, STREAM)
    from nav_msgs.msg import Odometry
    ros_probe.node.create_subscription(Odometry, 'odom', lambda m: None, STREAM)
    out = tmp_path / 'bag'
    rec = RosProcess('rl_nav_tools', 'recorder_node', ros_args=[
        '-p', f'output:={out}', '-p', 'split_max_messages:=3000'])
    node = ros_probe.node
    wait_for(lambda: node.count_subscribers('/episode_results') >= 2
             and node.count_subscribers('/transition_batches') >= 2
             and node.count_subscribers('/odom') >= 2, 30.0,
             message='the recorder subscribed (besides us)')
    n0 = len(results)
    # the recorder's readers match each publisher as discovery proceeds (a second or two):
    # let 25 episodes (about 1,000 steps) pass, and expect at least 4 of them in the bag
    wait_for(lambda: len(results) >= n0 + 25, 120.0, message='episodes while recording')
    assert rec.stop() == 0                      # SIGINT mid-run: bag closed with metadata
    assert 'messages in' in rec.output()

    recorded = [m for _, _, _, m in iter_messages([out], {'rl_nav_msgs/msg/EpisodeResult'})]
    assert len(recorded) >= 4, rec.output()
    # (the probe and the recorder each match the agent in their own time: compare from
    # the first episode both can have seen)
    first = min(r.episode_id for r in results)
    published = {(r.episode_id, r.steps, round(r.episode_return, 4)) for r in results}
    assert {(r.episode_id, r.steps, round(r.episode_return, 4)) for r in recorded
            if r.episode_id >= first} <= published
    # timestamps are sim time: each odometry message is stored at its own stamp's time
    # (the recorder's clock follows /clock; it may lag by a step or two)
    lags = []
    for _, msgtype, t, m in iter_messages([out], {'nav_msgs/msg/Odometry'}):
        lags.append(t - (m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec))
    assert lags and min(lags) >= -100_000_000, min(lags)
    assert sorted(lags)[len(lags) // 2] <= 500_000_000, sorted(lags)[len(lags) // 2]

    # every split is complete: metadata.yaml that `ros2 bag info` reads, and MCAP that the
    # independent mcap reader parses
    topics = set()
    for split in split_dirs(out):
        meta = yaml.safe_load((split / 'metadata.yaml').read_text())
        info = meta['rosbag2_bagfile_information']
        assert info['storage_identifier'] == 'mcap' and info['message_count'] > 0
        with open(split / f'{split.name}.mcap', 'rb') as f:
            n = sum(1 for _ in make_reader(f).iter_messages())
        assert n == info['message_count']
        topics |= {t['topic_metadata']['name'] for t in info['topics_with_message_count']}
    assert {'/scan', '/odom', '/cmd_vel', '/clock', '/episode_results',
            '/transition_batches', '/goal_pose'} <= topics

    recorded_transitions = list(iter_transitions([out]))
    published_seqs = {t.sequence for b in batches for t in b.transitions}
    assert recorded_transitions
    assert {t.sequence for t in recorded_transitions
            if t.sequence >= min(published_seqs)} <= published_seqs
    buf = ReplayBuffer(ObservationConfig().dim, 2, 100_000)      # the agent's layout
    assert fill_replay_buffer(buf, [out]) == len(recorded_transitions) == len(buf)
    first = recorded_transitions[0]
    assert buf.obs[0].tolist() == list(first.observation)
    assert buf.rew[0] == pytest.approx(first.reward)

    # the summary tool, and a trainer warm-started from the recording
    tool = RosProcess('rl_nav_tools', 'bag_summary', args=[
        str(out), '--render', str(tmp_path / 'png'), '--world', 'empty_room'])
    assert tool.wait(timeout=120) == 0, tool.output()
    assert f'{len(recorded)} episodes' in tool.output()
    assert list((tmp_path / 'png').glob('episode_*.png'))
    trainer = RosProcess('rl_nav_agent', 'trainer_node', ros_args=[
        '-p', f'run_dir:={tmp_path / "run"}', '-p', f'warm_start_bags:=[{out}]',
        '-p', 'hidden:=[16]'])
    try:
        wait_for(lambda: 'warm-started with' in trainer.output(), 60.0, message='warm start')
    finally:
        assert trainer.stop() == 0
    assert f'warm-started with {len(recorded_transitions)} transitions' in trainer.output()


def test_a_crash_loses_at_most_the_current_split(world, tmp_path):
    out = tmp_path / 'bag'
    rec = RosProcess('rl_nav_tools', 'recorder_node', ros_args=[
        '-p', f'output:={out}', '-p', 'split_max_messages:=400'])
    wait_for(lambda: sum((d / 'metadata.yaml').exists() for d in split_dirs(out)) >= 2,
             90.0, message='two closed splits')
    os.killpg(rec.proc.pid, signal.SIGKILL)
    rec.proc.wait(10)
    from rl_nav_agent.bags.replay import iter_messages
    closed = [d for d in split_dirs(out) if (d / 'metadata.yaml').exists()]
    assert len(closed) >= 2
    assert sum(1 for _ in iter_messages(closed)) == 400 * len(closed)
