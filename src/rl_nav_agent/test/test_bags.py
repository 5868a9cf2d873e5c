"""Bags written with rosbags: splits, metadata, MCAP read by the independent `mcap` reader,
sqlite3, and replay into a buffer."""

import numpy as np
import pytest
import yaml
from mcap.reader import make_reader
from rosbags.rosbag2 import Reader

from rl_nav_agent.bags.replay import fill_replay_buffer, iter_messages, iter_transitions
from rl_nav_agent.bags.typestore import make_typestore
from rl_nav_agent.bags.writer import SplitBagWriter, split_paths
from rl_nav_agent.algorithms.replay_buffer import ReplayBuffer

STORE = make_typestore()
T = 'rl_nav_msgs/msg/Transition'


def transition(i):
    Transition = STORE.types[T]
    Header = STORE.types['std_msgs/msg/Header']
    Time = STORE.types['builtin_interfaces/msg/Time']
    return Transition(
        header=Header(stamp=Time(sec=i, nanosec=0), frame_id=''), robot_id='r',
        publisher_id='', observation_layout='', reward_layout='', episode_id=0, step=i, sequence=i,
        observation=np.full(25, i, np.float32),
        action=np.array([0.5, -0.5], np.float32), reward=float(i), terminated=i % 7 == 6,
        next_observation=np.full(25, i + 1, np.float32), truncated=False, policy_version=1,
        log_prob=-1.0, value=float('nan'), pose=np.array([0.1 * i, 0.0, 0.0], np.float32),
        next_pose=np.array([0.1 * i + 0.1, 0.0, 0.0], np.float32),
        goal=np.array([3.0, 1.0], np.float32))


def write(tmp_path, storage, n=25, max_messages=10):
    writer = SplitBagWriter(tmp_path / 'rec', STORE, storage, max_messages=max_messages)
    writer.add_topic('/transitions', T)
    for i in range(n):
        writer.write('/transitions', (i + 1) * 100_000_000,
                     bytes(STORE.serialize_cdr(transition(i), T)))
    return writer.close()


@pytest.mark.parametrize('storage', ['mcap', 'sqlite3'])
def test_split_bags_are_complete_and_read_back(tmp_path, storage):
    splits = write(tmp_path, storage)
    assert [p.name for p in splits] == ['rec_0', 'rec_1', 'rec_2']
    assert split_paths(tmp_path / 'rec') == splits
    counts = []
    for bag in splits:
        meta = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
        counts.append(meta['message_count'])
        assert meta['storage_identifier'] == storage
        with Reader(bag) as reader:
            assert reader.message_count == meta['message_count']
    assert counts == [10, 10, 5]
    back = list(iter_transitions([tmp_path / 'rec']))
    assert [t.step for t in back] == list(range(25))
    np.testing.assert_array_equal(back[3].observation, np.full(25, 3, np.float32))


def test_mcap_files_are_readable_by_the_mcap_library(tmp_path):
    splits = write(tmp_path, 'mcap')
    seen = 0
    for bag in splits:
        with open(bag / f'{bag.name}.mcap', 'rb') as f:
            reader = make_reader(f)
            for schema, channel, message in reader.iter_messages():
                assert schema.name == T and schema.encoding == 'ros2msg'
                assert channel.topic == '/transitions' and channel.message_encoding == 'cdr'
                seen += 1
    assert seen == 25


def test_replay_fills_the_buffer_with_exactly_the_recorded_transitions(tmp_path):
    write(tmp_path, 'mcap')
    buf = ReplayBuffer(25, 2, 100)
    assert fill_replay_buffer(buf, [tmp_path / 'rec']) == 25
    assert len(buf) == 25
    np.testing.assert_array_equal(buf.obs[:25, 0], np.arange(25))
    np.testing.assert_array_equal(buf.rew[:25], np.arange(25))
    np.testing.assert_array_equal(buf.terminated[:25], [float(i % 7 == 6) for i in range(25)])
    small = ReplayBuffer(24, 2, 100)          # shapes that do not fit are skipped
    assert fill_replay_buffer(small, [tmp_path / 'rec']) == 0


def test_refuses_to_overwrite_and_unknown_storage(tmp_path):
    write(tmp_path, 'mcap')
    with pytest.raises(FileExistsError):
        SplitBagWriter(tmp_path / 'rec', STORE)
    with pytest.raises(ValueError, match='storage'):
        SplitBagWriter(tmp_path / 'other', STORE, 'rosbag1')


def test_a_recording_from_before_the_her_fields_still_replays(tmp_path):
    """Bags carry their message definitions: one written when Transition had no pose,
    next_pose and goal reads back with those (its transitions simply lack them)."""
    from rosbags.typesys import Stores, get_typestore, get_types_from_msg

    from rl_nav_agent.bags.typestore import msg_dir
    text = (msg_dir() / 'Transition.msg').read_text()
    old_text = '\n'.join(line for line in text.splitlines()
                         if not line.startswith(('float32[3] pose', 'float32[3] next_pose',
                                                 'float32[2] goal')))
    old = get_typestore(Stores.ROS2_JAZZY)
    old.register(get_types_from_msg(old_text, T))
    Transition, Header = old.types[T], old.types['std_msgs/msg/Header']
    Time = old.types['builtin_interfaces/msg/Time']
    writer = SplitBagWriter(tmp_path / 'old', old, 'mcap')
    writer.add_topic('/transitions', T)
    for i in range(5):
        msg = Transition(
            header=Header(stamp=Time(sec=i, nanosec=0), frame_id=''), robot_id='r',
            publisher_id='', observation_layout='', reward_layout='',
            episode_id=0, step=i, sequence=i, observation=np.full(25, i, np.float32),
            action=np.zeros(2, np.float32), reward=1.0, terminated=False,
            next_observation=np.full(25, i + 1, np.float32), truncated=False,
            policy_version=1, log_prob=-1.0, value=0.0)
        writer.write('/transitions', (i + 1) * 1000, bytes(old.serialize_cdr(msg, T)))
    writer.close()
    got = list(iter_transitions([tmp_path / 'old']))
    assert [t.sequence for t in got] == list(range(5)) and not hasattr(got[0], 'goal')
    buf = ReplayBuffer(25, 2, 10)
    assert fill_replay_buffer(buf, [tmp_path / 'old']) == 5


def test_append_continues_a_recording_and_sets_aside_a_split_cut_short(tmp_path):
    """A recorder restarted by a supervisor: the finished splits stay as they are, new
    ones are numbered after them, and one a crash left without metadata.yaml is renamed."""
    first = write(tmp_path, 'mcap')                            # rec_0, rec_1, rec_2
    cut = tmp_path / 'rec' / 'rec_3'
    cut.mkdir()
    (cut / 'rec_3.mcap').write_bytes(b'\x89MCAP0\r\n no footer')
    writer = SplitBagWriter(tmp_path / 'rec', STORE, 'mcap', max_messages=10, append=True)
    assert writer.earlier == first
    assert [p.name for p in writer.set_aside] == ['rec_3.unfinished'] and not cut.exists()
    writer.add_topic('/transitions', T)
    for i in range(12):
        writer.write('/transitions', (i + 1) * 100_000_000,
                     bytes(STORE.serialize_cdr(transition(i), T)))
    assert [p.name for p in writer.close()] == ['rec_4', 'rec_5']
    listed = split_paths(tmp_path / 'rec')
    assert [p.name for p in listed] == ['rec_0', 'rec_1', 'rec_2', 'rec_4', 'rec_5']
    assert len(list(iter_transitions(listed))) == 25 + 12
    again = SplitBagWriter(tmp_path / 'rec', STORE, append=True)   # set aside only once
    assert [p.name for p in again.set_aside] == ['rec_3.unfinished']
    with pytest.raises(FileExistsError, match='single bag'):
        SplitBagWriter(listed[0], STORE, append=True)


def test_a_type_filter_skips_splits_without_that_type(tmp_path):
    """A split that has no connection of the asked type yields nothing (rosbags reads
    every connection when given an empty list: the filter must not pass that on)."""
    writer = SplitBagWriter(tmp_path / 'rec', STORE, 'mcap', max_messages=3)
    writer.add_topic('/transitions', T)
    for i in range(3):                                   # split 0: transitions only
        raw = bytes(STORE.serialize_cdr(transition(i), T))
        writer.write('/transitions', (i + 1) * 1000, raw)
    clock = 'rosgraph_msgs/msg/Clock'
    writer.add_topic('/clock', clock)
    Clock, Time = STORE.types[clock], STORE.types['builtin_interfaces/msg/Time']
    for i in range(3):                                   # split 1: clock only
        writer.write('/clock', (i + 10) * 1000,
                     bytes(STORE.serialize_cdr(Clock(clock=Time(sec=i, nanosec=0)), clock)))
    writer.close()
    got = list(iter_messages([tmp_path / 'rec'], {clock}))
    assert [m.clock.sec for _, _, _, m in got] == [0, 1, 2]
    assert all(msgtype == clock for _, msgtype, _, _ in got)
