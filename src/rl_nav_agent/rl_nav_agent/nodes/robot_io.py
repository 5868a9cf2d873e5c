"""One robot's ROS endpoints in the agent: subscriptions, cmd_vel, the reset client, and
the step matcher fed by the subscriptions."""

from __future__ import annotations

import math
import time

import numpy as np
from geometry_msgs.msg import PoseStamped, Twist, TwistStamped
from nav_msgs.msg import OccupancyGrid, Odometry, Path
from sensor_msgs.msg import LaserScan

from rl_nav_common.complaints import Complaints, kind_of
from rl_nav_common.qos import LATCHED, PLAN, SENSOR, sensor_qos
from rl_nav_common.stamps import stamp_ns, time_msg
from rl_nav_msgs.msg import Contact
from rl_nav_msgs.srv import ResetEpisode
from rl_nav_agent.core.inputs import odom_problem, quaternion_note, scan_problem
from rl_nav_agent.core.observation import yaw_from_quaternion
from rl_nav_agent.core.step_sync import make_sync
from rl_nav_agent.nodes.contact_watch import ContactWatch
from rl_nav_agent.nodes.messages import grid_problem

PARTS = (('scan', LaserScan), ('odom', Odometry), ('contact', Contact))
FAR_FUTURE_NS = 3600 * 1_000_000_000


class RobotIO:
    def __init__(self, node, ns: str, p: dict, on_step, on_goal, callback_group,
                 on_plan=None, on_map=None):
        """on_step(entry) gets each complete step; on_goal(x, y) each goal_pose;
        on_plan(points (n, 2), stamp_ns) each plan in the odometry frame (None: plans are
        not subscribed); on_map(cells (rows, cols), origin (x, y), resolution) each map
        (None: maps are not subscribed)."""
        self.node, self.ns, self.max_odom_age = node, ns, p['max_odom_age']
        self.watch = ContactWatch(node, ns + 'contact', p['use_contact'])
        self.sync = make_sync(p['sync'], self.watch.expected, int(p['max_odom_age'] * 1e9))
        self.on_step = on_step
        self.last_step_ns = None        # stamp of the last complete step
        self.last_step_wall = None      # monotonic time it came
        self.last_scan = self.last_odom = None   # of the last complete step
        self.odom_frame = ''            # odometry's frame (goals must be in it)
        self.complaints = Complaints(node.get_logger(), p['warn_period'])
        self.stamped = p['cmd_vel_type'] == 'twist_stamped'
        self.base_frame = ''            # odometry's child frame: a stamped command's frame
        self.cmd_pub = node.create_publisher(TwistStamped if self.stamped else Twist,
                                             ns + 'cmd_vel', SENSOR)
        qos = sensor_qos(p['sensor_qos'])
        for part, kind in PARTS:
            node.create_subscription(kind, ns + part, lambda m, k=part: self._on_part(k, m),
                                     qos)
        node.create_subscription(PoseStamped, ns + 'goal_pose',
                                 lambda m: self._on_goal(m, on_goal), LATCHED)
        self.plans_heard = 0
        self.plan_sub = None if on_plan is None else node.create_subscription(
            Path, ns + 'plan', lambda m: self._on_plan(m, on_plan), PLAN)
        if on_map is not None:
            node.create_subscription(OccupancyGrid, ns + 'map',
                                     lambda m: self._on_map(m, on_map), LATCHED)
        self.reset_client = (node.create_client(ResetEpisode, ns + 'reset',
                                                callback_group=callback_group)
                             if p['use_reset'] else None)

    def _on_goal(self, msg: PoseStamped, on_goal):
        x, y = msg.pose.position.x, msg.pose.position.y
        if not (math.isfinite(x) and math.isfinite(y)):
            self._complain('goal_pose', f'position ({x}, {y}) is not finite')
            return
        on_goal(x, y)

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

    def planner_up(self) -> bool:
        """Whether a plan has come (plans not subscribed: True): a planner is up and hears
        the robot. With plan_wait an episode begins only then: in lockstep a whole episode
        can pass before a planner started beside it has discovered the simulator and the
        agent (a lockstep simulator steps on its timeout meanwhile, and the planner plans
        from that odometry)."""
        if self.plan_sub is None or self.plans_heard:
            return True
        self.node.get_logger().info(f'{self.ns}waiting for a planner on '
                                    f'{self.plan_sub.topic_name} (plan_wait > 0)',
                                    throttle_duration_sec=10.0)
        return False

    def _on_plan(self, msg: Path, on_plan):
        self.plans_heard += 1
        frame = msg.header.frame_id
        if self.odom_frame and frame != self.odom_frame:
            self._complain('plan', f"frame '{frame}' is not odometry's '{self.odom_frame}' "
                           '(no tf2 here: plan in the odometry frame)')
            return
        points = np.array([(q.pose.position.x, q.pose.position.y) for q in msg.poses],
                          float).reshape(-1, 2)
        if not np.isfinite(points).all():
            self._complain('plan', 'a pose that is not finite')
            return
        on_plan(points, stamp_ns(msg.header.stamp))

    def _on_map(self, msg: OccupancyGrid, on_map):
        problem = grid_problem(msg)
        frame = msg.header.frame_id
        if problem is None and self.odom_frame and frame != self.odom_frame:
            problem = (f"frame '{frame}' is not odometry's '{self.odom_frame}' (no tf2 here: "
                       'the map in the odometry frame)')
        if problem is not None:
            self._complain('map', problem)
            return
        info = msg.info
        on_map(np.asarray(msg.data, np.int8).reshape(info.height, info.width),
               (info.origin.position.x, info.origin.position.y), info.resolution)

    def _on_part(self, part: str, msg):
        if part == 'contact':
            self.watch.seen = True
        stamp = stamp_ns(msg.header.stamp)
        if not self._check(part, msg, stamp):
            return
        if part == 'odom':              # frames of odometry that passed its checks
            self.base_frame, self.odom_frame = msg.child_frame_id, msg.header.frame_id
        skipped = self.sync.skipped
        entry = self.sync.add(part, stamp, msg)
        if self.sync.skipped > skipped:
            self.node.get_logger().warning(
                f'{self.ns}no odometry within max_odom_age ({self.max_odom_age} s) of a '
                'scan: step skipped', throttle_duration_sec=5.0)
        if entry is not None:
            self.last_step_ns, self.last_step_wall = stamp, time.monotonic()
            self.last_scan, self.last_odom = entry['scan'], entry['odom']
            self.on_step(entry)

    @property
    def last_pose(self):
        """(x, y, yaw) of the last complete step's odometry, None before one."""
        if self.last_odom is None:
            return None
        q = self.last_odom.pose.pose
        return (q.position.x, q.position.y, yaw_from_quaternion(
            q.orientation.x, q.orientation.y, q.orientation.z, q.orientation.w))

    def command(self, v: float, w: float):
        """(v, w) on cmd_vel; stamped with the last step's time (the scan it answers)."""
        if self.stamped:
            cmd = TwistStamped()
            cmd.header.stamp = time_msg(self.last_step_ns or 0)
            cmd.header.frame_id = self.base_frame
            twist = cmd.twist
        else:
            cmd = twist = Twist()
        twist.linear.x, twist.angular.z = float(v), float(w)
        self.cmd_pub.publish(cmd)

    def request_reset(self, seed: int, done_callback):
        future = self.reset_client.call_async(ResetEpisode.Request(use_seed=True, seed=seed))
        future.add_done_callback(done_callback)
