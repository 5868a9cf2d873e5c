"""Watching a training run from outside, as soak and chaos do: each process's memory and
CPU from /proc, the run's topics from a node of its own, and the bag splits read back."""

from __future__ import annotations

import math
import os
import pathlib
import time

import rclpy
from rclpy.signals import SignalHandlerOptions
from rosgraph_msgs.msg import Clock

from rl_nav_agent.training.publishers import SequenceTracker, stream_key
from rl_nav_common.qos import LATCHED, STREAM
from rl_nav_msgs.msg import EpisodeResult, PolicyWeights, TrainingStats, TransitionBatch

TICKS = os.sysconf('SC_CLK_TCK')


def proc_stat(pid: int) -> tuple[float, float]:
    """(RSS MB, CPU seconds used) of a process; NaN when it is gone."""
    try:
        rss = next(int(line.split()[1]) / 1024.0 for line in
                   pathlib.Path(f'/proc/{pid}/status').read_text().splitlines()
                   if line.startswith('VmRSS:'))
        fields = pathlib.Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
        cpu = (int(fields[11]) + int(fields[12])) / TICKS       # utime + stime
        return rss, cpu
    except (OSError, StopIteration, IndexError, ValueError):
        return math.nan, math.nan


class Watch:
    """A node that counts what the run's topics carry. Transitions: sent (per stream, the
    publisher and robot, by sequence number), gaps (numbers skipped: lost in transit),
    restarts (a number not above the last: the publisher started again), the policy version
    the newest ones were chosen with. Policy weights (weights=True): the latest version and
    when it came. Training statistics: the latest message, and (t, transitions sent here,
    transitions the trainer received) at each one."""

    def __init__(self, name: str, weights: bool = False):
        self.context = rclpy.Context()
        # Ctrl-C must reach the program (a KeyboardInterrupt: stop, report what was seen),
        # not just shut the context down quietly
        rclpy.init(context=self.context, signal_handler_options=SignalHandlerOptions.NO)
        self.node = rclpy.create_node(name, context=self.context)
        self.executor = rclpy.executors.SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.stats = None
        self.stats_log = []             # (monotonic t, sent, trainer received, message)
        self.numbered_at_stats = []     # self.numbered at each of those
        self.clock_msgs = self.episodes = self.sent = 0
        self.sequences = SequenceTracker()    # per stream, as the trainer counts them
        self.acting_version = None      # policy_version of the newest transition
        self.published = None           # (version, monotonic t) of the newest weights
        self.last_transition_t = None
        self.last_stamp_ns = None       # sim time of the newest transition
        # batches first: the executor serves ready subscriptions in the order they were
        # made, and a statistics message taken before batches that had already arrived
        # would compare the trainer's count with too small a count of ours
        self.node.create_subscription(TransitionBatch, 'transition_batches', self._on_batch,
                                      STREAM)
        self.node.create_subscription(TrainingStats, 'training_stats', self._on_stats, STREAM)
        self.node.create_subscription(EpisodeResult, 'episode_results', self._on_result,
                                      STREAM)
        self.node.create_subscription(Clock, '/clock', self._on_clock, 10)
        if weights:
            self.node.create_subscription(PolicyWeights, 'policy_weights', self._on_weights,
                                          LATCHED)

    def _on_clock(self, _):
        self.clock_msgs += 1

    def _on_result(self, _):
        self.episodes += 1

    def _on_stats(self, msg: TrainingStats):
        self.stats = msg
        self.stats_log.append((time.monotonic(), self.sent,
                               msg.env_steps + msg.transitions_dropped, msg))
        self.numbered_at_stats.append(self.numbered)

    def _on_weights(self, msg: PolicyWeights):
        self.published = (int(msg.version), time.monotonic())

    def _on_batch(self, msg: TransitionBatch):
        for t in msg.transitions:
            self.sent += 1
            self.sequences.see(stream_key(t.publisher_id, t.robot_id), int(t.sequence))
            self.acting_version = int(t.policy_version)
        if msg.transitions:
            self.last_transition_t = time.monotonic()
            stamp = msg.transitions[-1].header.stamp
            self.last_stamp_ns = stamp.sec * 1_000_000_000 + stamp.nanosec

    @property
    def numbered(self) -> int:
        """Transitions the publishers numbered (each stream counts from 0): every one they
        sent, also those sent before this node matched them, as long as none restarted."""
        return sum(last + 1 for last in self.sequences.last.values())

    @property
    def gaps(self) -> int:
        return self.sequences.lost

    @property
    def restarts(self) -> int:
        return self.sequences.restarts

    def wait_for_trainer(self, timeout: float, node_name: str = 'trainer') -> bool:
        """Spin until the node `node_name` (the trainer) subscribes to transition_batches:
        an agent started before that sends its first transitions to whoever matched first
        (this monitor, a recorder) and the trainer never sees them, nor can count them as
        lost. Counting subscribers is not enough: a recorder subscribes too. False on
        timeout."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if any(info.node_name == node_name for info in
                   self.node.get_subscriptions_info_by_topic('transition_batches')):
                return True
            self.spin(0.1)
        return False

    def spin(self, seconds: float):
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=min(0.1, max(deadline - time.monotonic(), 0)))

    def close(self):
        self.node.destroy_node()
        rclpy.shutdown(context=self.context)


def read_splits(bag: pathlib.Path) -> list[dict]:
    """Every split of the recording, read back message by message. A split a crash left
    unfinished and the recorder set aside (<split>.unfinished) is listed as such."""
    from rosbags.rosbag2 import Reader

    from rl_nav_agent.bags.writer import UNFINISHED, split_paths
    splits = []
    if not bag.exists():
        return splits
    listed = split_paths(bag)
    for path in sorted(set(p for p in bag.iterdir() if p.is_dir()) - set(listed)):
        set_aside = path.name.endswith(UNFINISHED)
        splits.append({'split': path.name, 'readable': False, 'set_aside': set_aside,
                       'error': 'cut short by a crash, set aside' if set_aside
                       else 'no metadata.yaml (a split left unfinished)'})
    for path in listed:
        try:
            with Reader(path) as reader:
                count = sum(1 for _ in reader.messages())
            splits.append({'split': path.name, 'messages': count, 'readable': True})
        except Exception as exc:            # a torn or unreadable split: say which
            splits.append({'split': path.name, 'readable': False, 'error': str(exc)[:200]})
    return splits
