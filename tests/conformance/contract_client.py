"""The conformance suite's side of the simulator contract: discovers what the simulator
offers from the ROS graph, subscribes with compatible QoS, and drives the robot by
answering every scan with a command (so lockstep and free-running simulators alike
advance at their own pace; nothing here sleeps to pace steps)."""

from __future__ import annotations

import math
import threading
import time

from geometry_msgs.msg import PoseStamped, Twist, TwistStamped
from nav_msgs.msg import Odometry
from rclpy.qos import (DurabilityPolicy, QoSProfile, ReliabilityPolicy,
                       qos_profile_sensor_data)
from rosgraph_msgs.msg import Clock
from rosharness import wait_for
from sensor_msgs.msg import LaserScan

from contract_checks import stamp_ns
from rl_nav_msgs.msg import Contact
from rl_nav_msgs.srv import ResetEpisode

TYPES = {'scan': 'sensor_msgs/msg/LaserScan', 'odom': 'nav_msgs/msg/Odometry',
         'cmd_vel': ('geometry_msgs/msg/Twist', 'geometry_msgs/msg/TwistStamped'),
         'contact': 'rl_nav_msgs/msg/Contact',
         'goal_pose': 'geometry_msgs/msg/PoseStamped', 'clock': 'rosgraph_msgs/msg/Clock',
         'reset': 'rl_nav_msgs/srv/ResetEpisode'}
RELIABLE = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
DISCOVERY_TIMEOUT = 30.0      # wall s for the simulator's topics to appear
SETTLE = 2.0                  # wall s more for optional parts after the required ones


class ContractClient:
    def __init__(self, probe, ns: str = '', sync: str = 'stamp', max_age: float = 0.1):
        """sync 'stamp': a step's scan and odometry carry one stamp (the contract's rule);
        'latest': they may differ by up to max_age s (agent_node's sync:=latest)."""
        self.sync, self.max_age_ns = sync, int(max_age * 1e9)
        self.node = node = probe.node
        self.prefix = f'/{ns}/' if ns else '/'
        self.lock = threading.Lock()
        self.scans, self.odoms, self.contacts, self.clocks, self.goals = [], [], [], [], []
        self.controller = None      # f(scan) -> (v, w) | None, called on every scan
        self.commands_sent = 0
        self.info = {}
        wait_for(lambda: self._publisher('scan') and self._publisher('odom')
                 and self._subscriber('cmd_vel'), DISCOVERY_TIMEOUT,
                 message=f'{self.name("scan")}, {self.name("odom")} publishers and a '
                 f'{self.name("cmd_vel")} subscriber')
        deadline = time.monotonic() + SETTLE
        while time.monotonic() < deadline:      # optional parts may come up a bit later
            if all(self._publisher(p) for p in ('contact', 'goal_pose')) and \
                    self._publisher('clock') and self._service_type():
                break
            time.sleep(0.05)
        for part in ('scan', 'odom', 'contact', 'goal_pose', 'clock'):
            self.info[part] = self._publisher(part)
        self.info['cmd_vel'] = self._subscriber('cmd_vel')
        self.info['reset'] = self._service_type()
        self.sensor_qos = self._matching(self.info['scan'])
        # either type the contract allows (a simulator's cmd_vel_type), as it subscribes
        self.stamped = self.info['cmd_vel'].topic_type == 'geometry_msgs/msg/TwistStamped'
        self.cmd_pub = node.create_publisher(TwistStamped if self.stamped else Twist,
                                             self.name('cmd_vel'), 10)
        node.create_subscription(LaserScan, self.name('scan'), self._on_scan,
                                 self.sensor_qos)
        node.create_subscription(Odometry, self.name('odom'), self._keep(self.odoms),
                                 self._matching(self.info['odom']))
        if self.offers('contact'):
            node.create_subscription(Contact, self.name('contact'),
                                     self._keep(self.contacts),
                                     self._matching(self.info['contact']))
        if self.offers('clock'):
            node.create_subscription(Clock, '/clock', self._keep(self.clocks),
                                     qos_profile_sensor_data)
        self.reset_client = (node.create_client(ResetEpisode, self.name('reset'))
                             if self.offers('reset') else None)
        wait_for(lambda: self.cmd_pub.get_subscription_count() > 0, DISCOVERY_TIMEOUT,
                 message='the simulator to match our cmd_vel publisher')
        if self.reset_client is not None:
            wait_for(self.reset_client.service_is_ready, DISCOVERY_TIMEOUT,
                     message='the reset service')
        self.kick_until_scan()

    # ---- graph ------------------------------------------------------------------------
    def name(self, part: str) -> str:
        return '/clock' if part == 'clock' else self.prefix + part

    def _publisher(self, part):
        infos = [i for i in self.node.get_publishers_info_by_topic(self.name(part))
                 if i.node_name != self.node.get_name()]
        return infos[0] if infos else None

    def _subscriber(self, part):
        infos = [i for i in self.node.get_subscriptions_info_by_topic(self.name(part))
                 if i.node_name != self.node.get_name()]
        return infos[0] if infos else None

    def _service_type(self):
        for name, types in self.node.get_service_names_and_types():
            if name == self.name('reset'):
                return types
        return None

    def offers(self, part: str) -> bool:
        return self.info.get(part) is not None

    def why_not(self, part: str) -> str:
        return (f'no service {self.name(part)}' if part == 'reset'
                else f'nothing publishes {self.name(part)}')

    @staticmethod
    def _matching(info) -> QoSProfile:
        """A subscription that matches the publisher and loses nothing it can avoid."""
        if info is None or info.qos_profile.reliability == ReliabilityPolicy.RELIABLE:
            return RELIABLE
        return qos_profile_sensor_data

    def latched_goal_subscription(self):
        """A late-joining goal_pose subscriber (reliable + transient local, as the agent)."""
        store = []
        qos = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
        sub = self.node.create_subscription(PoseStamped, self.name('goal_pose'),
                                            store.append, qos)
        return sub, store

    # ---- recording and driving -----------------------------------------------------------
    def _keep(self, store):
        def cb(msg):
            with self.lock:
                store.append(msg)
        return cb

    def _on_scan(self, msg):
        with self.lock:
            self.scans.append(msg)
            controller = self.controller
        if controller is not None:
            command = controller(msg)
            if command is not None:
                self.command(*command)

    def command(self, v: float, w: float = 0.0):
        if self.stamped:
            msg = TwistStamped()
            scan = self.scans[-1] if self.scans else None    # (no lock: may be held)
            if scan is not None:
                msg.header.stamp = scan.header.stamp
            twist = msg.twist
        else:
            msg = twist = Twist()
        twist.linear.x, twist.angular.z = float(v), float(w)
        self.cmd_pub.publish(msg)
        self.commands_sent += 1

    def stop(self):
        with self.lock:
            self.controller = None

    def latest_scan(self):
        with self.lock:
            return self.scans[-1] if self.scans else None

    def now_ns(self) -> int:
        scan = self.latest_scan()
        return stamp_ns(scan.header.stamp) if scan is not None else -1

    def kick_until_scan(self, timeout: float = 15.0):
        """A lockstep simulator publishes its first step only when asked: send stop
        commands until scans arrive."""
        wait_for(lambda: self.scans or self.command(0.0, 0.0), timeout, interval=0.2,
                 message=f'a scan on {self.name("scan")}')

    def drive(self, controller, sim_seconds: float, timeout: float = 60.0,
              until=None) -> int:
        """Answer every scan with controller(scan) for sim_seconds of simulator time (or
        until until(scan) is true); returns the stamp (ns) at which driving began."""
        start = self.now_ns()
        end = start + int(sim_seconds * 1e9)
        done = []

        def step(scan):
            if stamp_ns(scan.header.stamp) >= end or (until is not None and until(scan)):
                done.append(scan)
                return None
            return controller(scan)

        with self.lock:
            self.controller = step
        self.command(*controller(self.latest_scan()))   # a lockstep sim waits for this
        try:
            wait_for(lambda: done, timeout,
                     message=f'{sim_seconds} s of simulator time (stamps from '
                     f'{start * 1e-9:.2f} s; now {self.now_ns() * 1e-9:.2f} s)')
        finally:
            self.stop()
        return start

    def turn_until(self, condition, w: float = 1.0, sim_seconds: float = 20.0):
        """Turn on the spot until condition(scan); False if it never held."""
        if condition(self.latest_scan()):
            return True
        self.drive(lambda s: (0.0, w), sim_seconds, until=condition)
        return condition(self.latest_scan())

    def _match(self, odoms, t_ns: int):
        """The odometry of the step stamped t_ns: the same stamp, or with sync 'latest'
        the nearest within max_age once one at or after t_ns is in."""
        if self.sync == 'stamp':
            return next((m for m in reversed(odoms) if stamp_ns(m.header.stamp) == t_ns),
                        None)
        near = [m for m in odoms if abs(stamp_ns(m.header.stamp) - t_ns) <= self.max_age_ns]
        if not near or max(stamp_ns(m.header.stamp) for m in odoms) < t_ns:
            return None
        return min(reversed(near), key=lambda m: abs(stamp_ns(m.header.stamp) - t_ns))

    def odom_at(self, t_ns: int, timeout: float = 10.0):
        def find():
            with self.lock:
                return self._match(self.odoms[-200:], t_ns)
        return wait_for(find, timeout, message=f'odometry stamped {t_ns * 1e-9:.3f} s'
                        + (' (+- max_age)' if self.sync == 'latest' else ''))

    def latest_pair(self, timeout: float = 10.0):
        """The newest scan with its step's odometry."""
        def find():
            with self.lock:
                odoms = self.odoms[-200:]
                for s in reversed(self.scans[-50:]):
                    o = self._match(odoms, stamp_ns(s.header.stamp))
                    if o is not None:
                        return s, o
        return wait_for(find, timeout, message='a scan and the odometry of its step')

    def since(self, store, t_ns: int) -> list:
        with self.lock:
            return [m for m in store if stamp_ns(m.header.stamp) >= t_ns]

    def reset(self, timeout: float = 10.0, **fields):
        future = self.reset_client.call_async(ResetEpisode.Request(**fields))
        wait_for(future.done, timeout, message='the reset response')
        return future.result()


def pose_of(odom) -> tuple[float, float, float]:
    from contract_checks import yaw
    p = odom.pose.pose.position
    return p.x, p.y, yaw(odom.pose.pose.orientation)


def finite(*values) -> bool:
    return all(math.isfinite(v) for v in values)
