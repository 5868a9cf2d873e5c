"""A test-side client of the simulator contract: subscriptions, commands, reset calls."""

import threading

from geometry_msgs.msg import Twist, TwistStamped
from nav_msgs.msg import Odometry
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from rosharness import wait_for
from sensor_msgs.msg import LaserScan

from rl_nav_msgs.msg import Contact
from rl_nav_msgs.srv import ResetEpisode

RELIABLE = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)


def stamp_ns(stamp) -> int:
    return stamp.sec * 1_000_000_000 + stamp.nanosec


class SimClient:
    """Records what one robot's topics carry; optionally answers each scan with a command."""

    def __init__(self, probe, ns: str = '', stamped: bool = False):
        node = probe.node
        self.stamped = stamped
        self.node, self.ns = node, ns
        self.lock = threading.Lock()
        self.scans, self.odoms, self.contacts, self.clocks = [], [], [], []
        self.controller = None          # f(scan) -> (v, w) or None: answer scans
        self.cmd_pub = node.create_publisher(TwistStamped if stamped else Twist,
                                             ns + 'cmd_vel', RELIABLE)
        node.create_subscription(LaserScan, ns + 'scan', self._on_scan, RELIABLE)
        node.create_subscription(Odometry, ns + 'odom', self._keep(self.odoms), RELIABLE)
        node.create_subscription(Contact, ns + 'contact', self._keep(self.contacts), RELIABLE)
        node.create_subscription(Clock, '/clock', self._keep(self.clocks), RELIABLE)
        self.reset_client = node.create_client(ResetEpisode, ns + 'reset')

    def _keep(self, store):
        def cb(msg):
            with self.lock:
                store.append(msg)
        return cb

    def _on_scan(self, msg):
        with self.lock:
            self.scans.append(msg)
        if self.controller is not None:
            command = self.controller(msg)
            if command is not None:
                self.command(*command)

    def command(self, v: float, w: float = 0.0):
        msg = TwistStamped() if self.stamped else Twist()
        twist = msg.twist if self.stamped else msg
        twist.linear.x, twist.angular.z = float(v), float(w)
        self.cmd_pub.publish(msg)

    def wait_ready(self, timeout=30.0):
        wait_for(lambda: self.reset_client.service_is_ready() and self.scans
                 and self.cmd_pub.get_subscription_count() > 0,
                 timeout, message=f'simulator topics/services under "{self.ns}"')

    def reset(self, timeout=10.0, **fields):
        request = ResetEpisode.Request(**fields)
        future = self.reset_client.call_async(request)
        wait_for(future.done, timeout, message='reset response')
        return future.result()

    def odom_at(self, t_ns: int, timeout=20.0):
        def find():
            with self.lock:
                for m in self.odoms:
                    if stamp_ns(m.header.stamp) == t_ns:
                        return m
        return wait_for(find, timeout, message=f'odom stamped {t_ns * 1e-9:.2f} s')

    def scan_at(self, t_ns: int, timeout=20.0):
        def find():
            with self.lock:
                for m in reversed(self.scans):
                    if stamp_ns(m.header.stamp) == t_ns:
                        return m
        return wait_for(find, timeout, message=f'scan stamped {t_ns * 1e-9:.2f} s')
