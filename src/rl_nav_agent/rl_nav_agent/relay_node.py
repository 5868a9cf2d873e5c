"""relay_node: republish every message of one type from `input` to `output`.

Like topic_tools' relay, but typed and available in the pip environment: bridge a robot's
namespaced topics to another name, or copy transitions from one trainer to another.

    ros2 run rl_nav_agent relay_node --ros-args -p message_type:=rl_nav_msgs/msg/Transition \
        -r input:=/robot_0/transitions -r output:=/transitions
"""

import importlib

import rclpy
from rcl_interfaces.msg import ParameterDescriptor
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from rl_nav_agent import shutdown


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
        self.declare_parameter('message_type', '', ParameterDescriptor(
            description="Type to relay, 'package/msg/Type'", read_only=True))
        self.declare_parameter('reliable', True, ParameterDescriptor(
            description='RELIABLE (true) or BEST_EFFORT (false) on both sides', read_only=True))
        self.declare_parameter('transient_local', False, ParameterDescriptor(
            description='TRANSIENT_LOCAL durability on both sides (latched topics)',
            read_only=True))
        self.declare_parameter('depth', 100, ParameterDescriptor(
            description='History depth (KEEP_LAST) on both sides', read_only=True))

        type_name = self.get_parameter('message_type').value
        msg_type = resolve_message_type(type_name)
        qos = QoSProfile(
            history=HistoryPolicy.KEEP_LAST,
            depth=int(self.get_parameter('depth').value),
            reliability=(ReliabilityPolicy.RELIABLE if self.get_parameter('reliable').value
                         else ReliabilityPolicy.BEST_EFFORT),
            durability=(DurabilityPolicy.TRANSIENT_LOCAL
                        if self.get_parameter('transient_local').value
                        else DurabilityPolicy.VOLATILE))
        self.relayed = 0
        self._pub = self.create_publisher(msg_type, 'output', qos)
        self._sub = self.create_subscription(msg_type, 'input', self._on_message, qos)
        self.get_logger().info(
            f'relaying {type_name}: {self._sub.topic_name} -> {self._pub.topic_name}')

    def _on_message(self, msg):
        self._pub.publish(msg)
        self.relayed += 1


def main(args=None):
    shutdown.init(args)
    node = None
    try:
        node = RelayNode()
        shutdown.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except ValueError as exc:
        # Configuration error: say what is wrong and exit non-zero.
        rclpy.logging.get_logger('relay').fatal(str(exc))
        raise SystemExit(2)
    finally:
        if node is not None:
            node.get_logger().info(f'relayed {node.relayed} message(s)')
            node.destroy_node()
        rclpy.try_shutdown()


if __name__ == '__main__':
    main()
