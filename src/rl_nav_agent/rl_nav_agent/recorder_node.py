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
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from rl_nav_agent import shutdown
from rl_nav_agent.bag_types import make_typestore
from rl_nav_agent.bag_writer import SplitBagWriter
from rl_nav_agent.ros_params import declare

DEFAULT_TOPICS = ['scan', 'odom', 'cmd_vel', 'goal_pose', 'contact', 'transition_batches',
                  'transitions', 'episode_results', '/clock']
LATCHED_TOPICS = {'goal_pose', 'policy_weights'}

PARAMS = [
    ('output', 'bags/recording', 'Folder of the recording (one sub-folder per split); must '
     'not exist or be empty'),
    ('storage', 'mcap', "Bag storage: 'mcap' or 'sqlite3'"),
    ('topics', DEFAULT_TOPICS, 'Topics to record (relative names resolve in this node\'s '
     'namespace); each is subscribed once its type is known from the graph'),
    ('split_max_messages', 0, 'Start a new split after this many messages (0 = no limit)'),
    ('split_max_bytes', 64 * 1024 * 1024, 'Start a new split after this many bytes of '
     'messages (0 = no limit)'),
    ('discovery_period', 0.5, 'Wall seconds between looks for new recordable topics'),
]


def message_class(type_name: str):
    package, _, name = type_name.split('/')
    return getattr(importlib.import_module(f'{package}.msg'), name)


class RecorderNode(Node):
    def __init__(self, sim_time_default: bool = True):
        overrides = [] if not sim_time_default else [Parameter('use_sim_time', value=True)]
        super().__init__('recorder', parameter_overrides=overrides)
        self.p = p = declare(self, PARAMS)
        self.typestore = make_typestore()
        self.writer = SplitBagWriter(p['output'], self.typestore, p['storage'],
                                     p['split_max_messages'], p['split_max_bytes'])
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
            latched = self.wanted[name].lstrip('/').split('/')[-1] in LATCHED_TOPICS
            qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                             durability=(DurabilityPolicy.TRANSIENT_LOCAL if latched
                                         else DurabilityPolicy.VOLATILE))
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
    shutdown.init(argv)
    node = None
    try:
        node = RecorderNode(sim_time_default=not any('use_sim_time' in a for a in argv))
        shutdown.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except (ValueError, FileExistsError) as exc:
        rclpy.logging.get_logger('recorder').fatal(str(exc))
        raise SystemExit(2)
    finally:
        if node is not None:
            node.get_logger().info(node.close())
            node.destroy_node()
        rclpy.try_shutdown()


if __name__ == '__main__':
    main()
