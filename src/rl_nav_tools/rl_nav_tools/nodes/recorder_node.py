"""recorder_node: record topics to rosbag2 bags (MCAP by default, or sqlite3) with rosbags.

Messages are recorded as they arrive on the wire (raw CDR, no deserialisation), stamped
with this node's clock, which follows /clock (use_sim_time defaults to true here). The
recording is split into complete bags (`split_max_messages`, `split_max_bytes`); on SIGINT
or SIGTERM the current split is closed with its metadata. Episode boundaries are the
rl_nav_msgs/EpisodeResult messages on `episode_results`.

    recorder_node --ros-args -p output:=runs/demo/train_bag -p storage:=mcap
"""

from __future__ import annotations

import importlib
import sys

import rclpy
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from rl_nav_common.node_main import ConfigError, run
from rl_nav_common.param_table import Param
from rl_nav_common.ros_params import declare_table
from rl_nav_agent.bags.typestore import make_typestore
from rl_nav_agent.bags.writer import SplitBagWriter

DEFAULT_TOPICS = ['scan', 'odom', 'cmd_vel', 'goal_pose', 'contact', 'transition_batches',
                  'transitions', 'episode_results', '/clock']

PARAMS = [
    Param('output', 'bags/recording', 'Folder of the recording (one sub-folder per split); '
          'must not exist or be empty, unless append'),
    Param('append', False, 'Continue the recording in output (a recorder restarted by a '
          'supervisor): new splits are numbered after the existing ones, and a split a crash '
          'left unfinished (no metadata.yaml) is renamed <split>.unfinished'),
    Param('storage', 'mcap', "Bag storage: 'mcap' or 'sqlite3'", choices=('mcap', 'sqlite3')),
    Param('topics', DEFAULT_TOPICS, "Topics to record (relative names resolve in this "
          "node's namespace); each is subscribed once its type and a publisher are known "
          'from the graph, with QoS matching its publishers'),
    Param('split_max_messages', 0, 'Start a new split after this many messages (0 = no '
          'limit)', low=0),
    Param('split_max_bytes', 64 * 1024 * 1024, 'Start a new split after this many bytes of '
          'messages (0 = no limit)', low=0),
    Param('queue_depth', 1000, 'Messages of one topic that may wait to be written (the '
          "subscription's history depth): what a slow disk can hold up; beyond it a reliable "
          'publisher is held back, a best-effort one loses the oldest', low=1),
    Param('discovery_period', 0.5, 'Wall seconds between looks for new recordable topics',
          low=0.01),
]


def matching_qos(publishers, depth: int = 1000) -> QoSProfile:
    """The QoS to record a topic with, from its publishers' offers (as rosbag2 does):
    reliable only if every publisher is reliable (a reliable reader matches no best-effort
    writer), transient local only if every publisher is (latched topics stay latched)."""
    offers = [info.qos_profile for info in publishers]
    reliable = all(q.reliability == ReliabilityPolicy.RELIABLE for q in offers)
    latched = all(q.durability == DurabilityPolicy.TRANSIENT_LOCAL for q in offers)
    return QoSProfile(depth=depth,
                      reliability=(ReliabilityPolicy.RELIABLE if reliable
                                   else ReliabilityPolicy.BEST_EFFORT),
                      durability=(DurabilityPolicy.TRANSIENT_LOCAL if latched
                                  else DurabilityPolicy.VOLATILE))


def message_class(type_name: str):
    package, _, name = type_name.split('/')
    return getattr(importlib.import_module(f'{package}.msg'), name)


class RecorderNode(Node):
    def __init__(self, sim_time_default: bool = True):
        overrides = [] if not sim_time_default else [Parameter('use_sim_time', value=True)]
        super().__init__('recorder', parameter_overrides=overrides)
        self.p = p = declare_table(self, PARAMS)
        self.typestore = make_typestore()
        try:
            self.writer = SplitBagWriter(p['output'], self.typestore, p['storage'],
                                         p['split_max_messages'], p['split_max_bytes'],
                                         append=p['append'])
        except FileExistsError as exc:
            raise ConfigError(f'parameter output: {exc}') from None
        if self.writer.earlier or self.writer.set_aside:
            self.get_logger().warning(
                f"appending to {p['output']}: {len(self.writer.earlier)} finished split(s)"
                + (f", set aside {len(self.writer.set_aside)} unfinished: "
                   f"{', '.join(x.name for x in self.writer.set_aside)}"
                   if self.writer.set_aside else ''))
        self.wanted = {self.resolve_topic_name(t): t for t in p['topics']}
        self.subscribed = {}
        self.counts = {}
        self.create_timer(p['discovery_period'], self._discover,
                          clock=rclpy.clock.Clock(clock_type=rclpy.clock.ClockType.STEADY_TIME))
        self._discover()
        self.get_logger().info(f"recording {sorted(self.wanted)} to {p['output']} "
                               f"({p['storage']})")

    def _discover(self):
        for name, types in self.get_topic_names_and_types():
            if name not in self.wanted or name in self.subscribed or not types:
                continue
            msgtype = types[0]
            try:
                cls = message_class(msgtype)
            except (ImportError, AttributeError, ValueError):
                self.get_logger().warning(f'{name}: type {msgtype} not importable, skipped',
                                          throttle_duration_sec=30.0)
                continue
            if msgtype not in self.typestore.fielddefs:
                self.get_logger().warning(f'{name}: type {msgtype} unknown to the bag '
                                          'typestore, skipped', throttle_duration_sec=30.0)
                continue
            publishers = self.get_publishers_info_by_topic(name)
            if not publishers:
                continue                # the QoS to match is not known yet
            qos = matching_qos(publishers, self.p['queue_depth'])
            self.writer.add_topic(name, msgtype)
            self.counts[name] = 0
            self.subscribed[name] = self.create_subscription(
                cls, name, lambda data, n=name: self._on_message(n, data), qos, raw=True)

    def _on_message(self, topic: str, data: bytes):
        self.writer.write(topic, self.get_clock().now().nanoseconds, data)
        self.counts[topic] += 1

    def close(self) -> str:
        splits = self.writer.close()
        per_topic = ', '.join(f'{t} {c}' for t, c in sorted(self.counts.items()))
        return (f'{self.writer.total} messages in {len(splits)} split(s) under '
                f"{self.p['output']}: {per_topic}")


def main(args=None):
    argv = sys.argv if args is None else args
    run(lambda: RecorderNode(sim_time_default=not any('use_sim_time' in a for a in argv)),
        'recorder', argv)


if __name__ == '__main__':
    main()
