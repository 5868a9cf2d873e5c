"""relay_node: republish every message of one type from `input` to `output`.

Like topic_tools' relay, but typed and available in the pip environment: bridge a robot's
namespaced topics to another name, or copy transitions from one trainer to another.

    ros2 run rl_nav_agent relay_node --ros-args -p message_type:=rl_nav_msgs/msg/Transition \
        -r input:=/robot_0/transitions -r output:=/transitions
"""

import importlib

from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from rl_nav_common.node_main import run
from rl_nav_common.param_table import Param
from rl_nav_common.ros_params import declare_table

PARAMS = [
    Param('message_type', '', "Type to relay, 'package/msg/Type'"),
    Param('reliable', True, 'RELIABLE (true) or BEST_EFFORT (false) on both sides'),
    Param('transient_local', False, 'TRANSIENT_LOCAL durability on both sides (latched '
          'topics)'),
    Param('depth', 100, 'History depth (KEEP_LAST) on both sides', low=1),
]


def resolve_message_type(name: str):
    """Return the message class for 'pkg/msg/Type' (or 'pkg/Type'); ValueError if unknown."""
    parts = name.strip().split('/')
    if len(parts) == 2:
        parts = [parts[0], 'msg', parts[1]]
    if len(parts) != 3 or parts[1] != 'msg' or not all(parts):
        raise ValueError(f"message_type '{name}' is not of the form 'package/msg/Type'")
    package, _, type_name = parts
    try:
        module = importlib.import_module(f'{package}.msg')
    except ImportError as exc:
        raise ValueError(f"message_type '{name}': package '{package}' has no Python "
                         f'messages installed ({exc})') from exc
    cls = getattr(module, type_name, None)
    if cls is None or not hasattr(cls, 'get_fields_and_field_types'):
        raise ValueError(f"message_type '{name}': '{package}' has no message '{type_name}'")
    return cls


class RelayNode(Node):
    """Subscribe `input`, publish each message unchanged on `output`."""

    def __init__(self):
        super().__init__('relay')
        p = declare_table(self, PARAMS)
        msg_type = resolve_message_type(p['message_type'])
        qos = QoSProfile(
            history=HistoryPolicy.KEEP_LAST, depth=p['depth'],
            reliability=(ReliabilityPolicy.RELIABLE if p['reliable']
                         else ReliabilityPolicy.BEST_EFFORT),
            durability=(DurabilityPolicy.TRANSIENT_LOCAL if p['transient_local']
                        else DurabilityPolicy.VOLATILE))
        self.relayed = 0
        self._pub = self.create_publisher(msg_type, 'output', qos)
        self._sub = self.create_subscription(msg_type, 'input', self._on_message, qos)
        self.get_logger().info(
            f"relaying {p['message_type']}: {self._sub.topic_name} -> {self._pub.topic_name}")

    def _on_message(self, msg):
        self._pub.publish(msg)
        self.relayed += 1

    def close(self) -> str:
        return f'relayed {self.relayed} message(s)'


def main(args=None):
    run(RelayNode, 'relay', args)


if __name__ == '__main__':
    main()
