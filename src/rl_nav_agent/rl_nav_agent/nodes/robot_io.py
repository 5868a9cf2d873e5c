"""One robot's ROS endpoints in the agent: subscriptions, cmd_vel, the reset client, and
the step matcher fed by the subscriptions."""

from __future__ import annotations

from geometry_msgs.msg import PoseStamped, Twist
from nav_msgs.msg import Odometry
from sensor_msgs.msg import LaserScan

from rl_nav_common.qos import LATCHED, SENSOR, sensor_qos
from rl_nav_common.stamps import stamp_ns
from rl_nav_msgs.msg import Contact
from rl_nav_msgs.srv import ResetEpisode
from rl_nav_agent.core.step_sync import make_sync
from rl_nav_agent.nodes.contact_watch import ContactWatch

PARTS = (('scan', LaserScan), ('odom', Odometry), ('contact', Contact))


class RobotIO:
    def __init__(self, node, ns: str, p: dict, on_step, on_goal, callback_group):
        """on_step(entry) gets each complete step; on_goal(x, y) each goal_pose."""
        self.node, self.ns, self.max_odom_age = node, ns, p['max_odom_age']
        self.watch = ContactWatch(node, ns + 'contact', p['use_contact'])
        self.sync = make_sync(p['sync'], self.watch.expected, int(p['max_odom_age'] * 1e9))
        self.on_step = on_step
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

    def _on_part(self, part: str, msg):
        if part == 'contact':
            self.watch.seen = True
        skipped = self.sync.skipped
        entry = self.sync.add(part, stamp_ns(msg.header.stamp), msg)
        if self.sync.skipped > skipped:
            self.node.get_logger().warning(
                f'{self.ns}no odometry within max_odom_age ({self.max_odom_age} s) of a '
                'scan: step skipped', throttle_duration_sec=5.0)
        if entry is not None:
            self.on_step(entry)

    def command(self, v: float, w: float):
        cmd = Twist()
        cmd.linear.x, cmd.angular.z = float(v), float(w)
        self.cmd_pub.publish(cmd)

    def request_reset(self, seed: int, done_callback):
        future = self.reset_client.call_async(ResetEpisode.Request(use_seed=True, seed=seed))
        future.add_done_callback(done_callback)
