"""Reading recorded transitions back: into a replay buffer (warm start), or as records."""

from __future__ import annotations

from rosbags.highlevel import AnyReader

from rl_nav_agent.bags.typestore import make_typestore
from rl_nav_agent.bags.writer import split_paths
from rl_nav_agent.training.validation import usable

TRANSITION = 'rl_nav_msgs/msg/Transition'
BATCH = 'rl_nav_msgs/msg/TransitionBatch'


def iter_messages(paths, msgtypes=None, typestore=None):
    """(topic, msgtype, timestamp_ns, message) over every bag of every recording given.
    Messages are read with the definitions the bag itself carries, so a recording made
    before a message gained fields still reads (its messages simply lack them); the
    typestore (ours by default) serves bags that carry none."""
    store = typestore or make_typestore()
    for root in paths:
        for bag in split_paths(root):
            with AnyReader([bag], default_typestore=store) as reader:
                conns = [c for c in reader.connections
                         if msgtypes is None or c.msgtype in msgtypes]
                if not conns:           # (rosbags reads every connection when given none)
                    continue
                for conn, t, raw in reader.messages(connections=conns):
                    yield conn.topic, conn.msgtype, t, reader.deserialize(raw, conn.msgtype)


def iter_transitions(paths, typestore=None):
    for _, msgtype, _, msg in iter_messages(paths, {TRANSITION, BATCH}, typestore):
        if msgtype == BATCH:
            yield from msg.transitions
        else:
            yield msg


def fill_replay_buffer(buffer, paths) -> int:
    """Add every recorded transition whose shapes fit the buffer and whose values are all
    finite (training.validation.usable, as for transitions from topics); returns how many."""
    n = 0
    obs_dim, act_dim = buffer.obs.shape[1], buffer.act.shape[1]
    for t in iter_transitions(paths):
        arrays = usable(obs_dim, act_dim, t.observation, t.action, t.reward,
                        t.next_observation)
        if arrays is None:
            continue
        obs, act, nxt = arrays
        buffer.add(obs, act, float(t.reward), nxt, bool(t.terminated))
        n += 1
    return n
