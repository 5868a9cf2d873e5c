"""One robot's ROS endpoints in the agent: subscriptions, cmd_vel, the reset client, and
the step matcher fed by the subscriptions."""

from __future__ import annotations


from geometry_msgs.msg import PoseStamped, Twist
from nav_msgs.msg import Odometry
from sensor_msgs.msg import LaserScan

from rl_nav_common.complaints import Complaints, kind_of
from rl_nav_common.qos import LATCHED, SENSOR, sensor_qos
from rl_nav_common.stamps import stamp_ns
from rl_nav_msgs.msg import Contact
from rl_nav_msgs.srv import ResetEpisode
from rl_nav_agent.core.inputs import odom_problem, quaternion_note, scan_problem
from rl_nav_agent.core.step_sync import make_sync
from rl_nav_agent.nodes.contact_watch import ContactWatch

PARTS = (('scan', LaserScan), ('odom', Odometry), ('contact', Contact))
FAR_FUTURE_NS = 3600 * 1_000_000_000


class RobotIO:
    def __init__(self, node, ns: str, p: dict, on_step, on_goal, callback_group):
        """on_step(entry) gets each complete step; on_goal(x, y) each goal_pose."""
        self.node, self.ns, self.max_odom_age = node, ns, p['max_odom_age']
        self.watch = ContactWatch(node, ns + 'contact', p['use_contact'])
        self.sync = make_sync(p['sync'], self.watch.expected, int(p['max_odom_age'] * 1e9),
                              p['max_pending_steps'])
        self.on_step = on_step
        self.last_step_ns = None        # stamp of the last complete step
        self.complaints = Complaints(node.get_logger(), p['warn_period'])
        self.cmd_pub = node.create_publisher(Twist, ns + 'cmd_vel', SENSOR)
        qos = sensor_qos(p['sensor_qos'])
        for part, kind in PARTS:
            node.create_subscription(kind, ns + part, lambda m, k=part: self._on_part(k, m),
                                     qos)
        node.create_subscription(
            PoseStamped, ns + 'goal_pose',
            lambda m: on_goal(m.pose.position.x, m.pose.position.y), LATCHED)
        self.reset_client = (node.create_client(ResetEpisode, ns + 'reset',
                                                callback_group=callback_group)
                             if p['use_reset'] else None)

    def _complain(self, what: str, problem: str, skipped: bool = True):
        self.complaints.warn(kind_of(what, problem, str(skipped)),
                             f"{self.ns}{what}: {problem}{': skipped' if skipped else ''}")

    def _check(self, part: str, msg, stamp: int) -> bool:
        """False (logged) when the message must not make a step."""
        if part == 'scan':
            problem, note = scan_problem(msg.ranges, msg.angle_min, msg.angle_max,
                                         msg.angle_increment, msg.range_min, msg.range_max,
                                         len(msg.intensities))
            if problem or note:
                self._complain('scan', problem or note, skipped=problem is not None)
            if problem:
                return False
        elif part == 'odom':
            pose = msg.pose.pose
            q = (pose.orientation.x, pose.orientation.y, pose.orientation.z,
                 pose.orientation.w)
            problem, unit = odom_problem((pose.position.x, pose.position.y), q)
            if problem:
                self._complain('odom', problem)
                return False
            note = quaternion_note(q)
            if note:
                self._complain('odom', note, skipped=False)
                o = pose.orientation
                o.x, o.y, o.z, o.w = unit
        if self.last_step_ns is not None:
            if stamp < self.last_step_ns - 1_000_000_000:
                self._complain(part, f'stamp {stamp / 1e9:.3f} s is before the last step '
                               f'({self.last_step_ns / 1e9:.3f} s): time went back '
                               '(simulator restarted, or a stale message)', skipped=False)
            elif stamp > self.last_step_ns + FAR_FUTURE_NS:
                self._complain(part, f'stamp {stamp / 1e9:.3f} s is more than an hour after '
                               f'the last step ({self.last_step_ns / 1e9:.3f} s)',
                               skipped=False)
        return True

    def _on_part(self, part: str, msg):
        if part == 'contact':
            self.watch.seen = True
        stamp = stamp_ns(msg.header.stamp)
        if not self._check(part, msg, stamp):
            return
        skipped = self.sync.skipped
        entry = self.sync.add(part, stamp, msg)
        if self.sync.skipped > skipped:
            self.node.get_logger().warning(
                f'{self.ns}no odometry within max_odom_age ({self.max_odom_age} s) of a '
                'scan: step skipped', throttle_duration_sec=5.0)
        if entry is not None:
            self.last_step_ns = stamp
            self.on_step(entry)

    def command(self, v: float, w: float):
        cmd = Twist()
        cmd.linear.x, cmd.angular.z = float(v), float(w)
        self.cmd_pub.publish(cmd)

    def request_reset(self, seed: int, done_callback):
        future = self.reset_client.call_async(ResetEpisode.Request(use_seed=True, seed=seed))
        future.add_done_callback(done_callback)
