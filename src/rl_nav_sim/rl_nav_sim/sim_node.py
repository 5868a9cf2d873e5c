"""sim_node: the simulator core behind ROS 2 topics, the reference simulator of rl_nav.

Per robot (relative names; with n_robots > 1 under <robot_prefix><i>/):
  publishes  scan (sensor_msgs/LaserScan), odom (nav_msgs/Odometry),
             goal_pose (geometry_msgs/PoseStamped, reliable + transient local),
             contact (rl_nav_msgs/Contact)
  subscribes cmd_vel (geometry_msgs/Twist, or TwistStamped with cmd_vel_stamped)
  serves     reset (rl_nav_msgs/ResetEpisode)
and /clock (rosgraph_msgs/Clock), /tf and /tf_static when tf2_msgs is installed.

The node owns time: every message is stamped from the step counter, and /clock is
published once per step. In lockstep mode a step happens as soon as every robot has sent a
command since the last step (or lockstep_timeout wall seconds have passed); no sleeps.
"""

from __future__ import annotations

import array
import math

import numpy as np
from builtin_interfaces.msg import Time
from geometry_msgs.msg import PoseStamped, Twist, TwistStamped
from nav_msgs.msg import Odometry
from rclpy.clock import Clock, ClockType
from rclpy.event_handler import PublisherEventCallbacks
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import LaserScan

from rl_nav_msgs.msg import Contact
from rl_nav_msgs.srv import ResetEpisode
from rl_nav_sim import params as P
from rl_nav_sim import shutdown
from rl_nav_sim.robot import valid_command
from rl_nav_sim.ros_params import declare_table
from rl_nav_sim.simulator import ResetError, Simulator
from rl_nav_sim.world import WorldError

try:   # tf2_msgs is part of every ROS install, but not of the PyPI wheels
    from geometry_msgs.msg import TransformStamped
    from tf2_msgs.msg import TFMessage
except ImportError:
    TFMessage = None

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
SENSOR_PUB = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
COMMAND_SUB = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE)


def yaw_quaternion(theta: float):
    return 0.0, 0.0, math.sin(theta / 2.0), math.cos(theta / 2.0)


class _Robot:
    """ROS endpoints and lockstep bookkeeping of one simulated robot."""

    def __init__(self, index: int, namespace: str, frame_prefix: str):
        self.index, self.ns, self.frame_prefix = index, namespace, frame_prefix
        self.command = (0.0, 0.0)
        self.fresh = False            # a command arrived since the last step
        self.last_command_ns = None   # sim time of the last valid command
        self.rejected = 0
        self.msgs = None              # reused scan, odom, contact messages


class SimNode(Node):
    def __init__(self):
        super().__init__('sim')
        # No per-publisher QoS-event handlers: each is one more entity the executor waits on
        # every step; subscribers still report incompatible QoS on their side.
        self._pub_events = PublisherEventCallbacks(use_default_callbacks=False)
        self.v = v = declare_table(self, P.PARAMS)
        self.sim = Simulator(v['world'], v['n_robots'], P.robot_config(v), P.lidar_config(v),
                             P.sim_config(v), seed=v['seed'])
        self.period_ns = int(round(v['control_period'] * 1e9))
        self.cmd_timeout_ns = int(round(v['cmd_timeout'] * 1e9))
        n = v['n_robots']
        self.robots = []
        for i in range(n):
            ns = f"{v['robot_prefix']}{i}/" if n > 1 else ''
            self.robots.append(_Robot(i, ns, ns))
        self.clock_pub = self._publisher(ClockMsg, '/clock', SENSOR_PUB)
        self.tf_pub = self.tf_static_pub = None
        if v['publish_tf'] and TFMessage is not None:
            self.tf_pub = self._publisher(TFMessage, '/tf', SENSOR_PUB)
            self.tf_static_pub = self._publisher(TFMessage, '/tf_static', LATCHED)
        twist_type = TwistStamped if v['cmd_vel_stamped'] else Twist
        for r in self.robots:
            r.scan_pub = self._publisher(LaserScan, r.ns + 'scan', SENSOR_PUB)
            r.odom_pub = self._publisher(Odometry, r.ns + 'odom', SENSOR_PUB)
            r.contact_pub = self._publisher(Contact, r.ns + 'contact', SENSOR_PUB)
            r.goal_pub = self._publisher(PoseStamped, r.ns + 'goal_pose', LATCHED)
            r.cmd_sub = self.create_subscription(
                twist_type, r.ns + 'cmd_vel', lambda m, r=r: self._on_cmd(r, m), COMMAND_SUB)
            r.reset_srv = self.create_service(
                ResetEpisode, r.ns + 'reset', lambda q, s, r=r: self._on_reset(r, q, s))
        self._scan_template = self._make_scan_template()
        self.steady = Clock(clock_type=ClockType.STEADY_TIME)
        self._last_step_wall = self.steady.now().nanoseconds
        if v['mode'] == 'realtime':
            self.timer = self.create_timer(v['control_period'] / v['real_time_factor'],
                                           self._advance, clock=self.steady)
        else:
            self.lockstep_timeout_ns = int(v['lockstep_timeout'] * 1e9)
            self.timer = self.create_timer(v['lockstep_timeout'] / 4.0, self._on_watch,
                                           clock=self.steady)
        self.timeout_steps = 0
        self._publish_static_tf()
        obs = self.sim.observe()
        for r in self.robots:
            self._publish_goal(r)
        self._publish(obs)
        self.get_logger().info(
            f"simulating {n} robot(s) in '{v['world']}' ({v['mode']}, "
            f"{v['control_period']} s/step, {v['lidar_beams']} beams); tf "
            f"{'on' if self.tf_pub else 'off (tf2_msgs not installed)'}")

    def _publisher(self, msg_type, topic, qos):
        return self.create_publisher(msg_type, topic, qos, event_callbacks=self._pub_events)

    # ---- time -------------------------------------------------------------------------
    def sim_time_ns(self) -> int:
        return self.sim.step_count * self.period_ns

    def _stamp(self) -> Time:
        t = self.sim_time_ns()
        return Time(sec=t // 1_000_000_000, nanosec=t % 1_000_000_000)

    # ---- commands and stepping ----------------------------------------------------------
    def _on_cmd(self, robot: _Robot, msg):
        twist = msg.twist if isinstance(msg, TwistStamped) else msg
        v, w = twist.linear.x, twist.angular.z
        if not valid_command(v, w):
            robot.rejected += 1
            self.get_logger().warning(
                f'{robot.ns}cmd_vel: rejected non-finite command (v={v}, w={w}); robot '
                f'stopped ({robot.rejected} rejected so far)', throttle_duration_sec=2.0)
            v, w = 0.0, 0.0
        robot.command = (v, w)
        robot.last_command_ns = self.sim_time_ns()
        robot.fresh = True
        if self.v['mode'] == 'lockstep' and all(r.fresh for r in self.robots):
            self._advance()

    def _on_watch(self):
        if self.steady.now().nanoseconds - self._last_step_wall >= self.lockstep_timeout_ns:
            self.timeout_steps += 1
            self._advance()

    def _advance(self):
        now = self.sim_time_ns()
        commands = np.zeros((len(self.robots), 2))
        for r in self.robots:
            if r.last_command_ns is not None and now - r.last_command_ns <= self.cmd_timeout_ns:
                commands[r.index] = r.command
            r.fresh = False
        obs = self.sim.step(commands)
        self._last_step_wall = self.steady.now().nanoseconds
        self._publish(obs)

    # ---- reset ------------------------------------------------------------------------
    def _on_reset(self, robot: _Robot, request, response):
        start = goal = None
        if request.use_start:
            start = (request.start.x, request.start.y, request.start.theta)
        if request.use_goal:
            goal = (request.goal.x, request.goal.y)
        try:
            result = self.sim.reset(robot.index,
                                    seed=request.seed if request.use_seed else None,
                                    world=request.world or None, start=start, goal=goal)
        except (ResetError, WorldError) as exc:
            response.success, response.message = False, str(exc)
            self.get_logger().warning(f'{robot.ns}reset refused: {exc}')
            return response
        robot.command, robot.fresh, robot.last_command_ns = (0.0, 0.0), False, None
        stamp = self._stamp()
        response.success = True
        response.message = (f"episode {result.episode_id} in '{result.world}' "
                            f'(seed {result.seed})')
        response.episode_id = result.episode_id
        response.seed = result.seed
        response.stamp = stamp
        response.start_pose = self._pose_stamped(result.start[:2], result.start[2], stamp)
        response.goal_pose = self._pose_stamped(result.goal, 0.0, stamp)
        self._publish_goal(robot)
        self._publish(self.sim.observe(), only=robot)   # first observation of the episode
        self._last_step_wall = self.steady.now().nanoseconds   # lockstep wait starts anew
        return response

    # ---- publishing -------------------------------------------------------------------
    def _frame(self, robot, key):
        return robot.frame_prefix + self.v[key]

    def _pose_stamped(self, xy, theta, stamp) -> PoseStamped:
        msg = PoseStamped()
        msg.header.stamp = stamp
        msg.header.frame_id = self.v['odom_frame'] if len(self.robots) == 1 else ''
        msg.pose.position.x, msg.pose.position.y = float(xy[0]), float(xy[1])
        (msg.pose.orientation.x, msg.pose.orientation.y, msg.pose.orientation.z,
         msg.pose.orientation.w) = yaw_quaternion(theta)
        return msg

    def _publish_goal(self, robot):
        goal = self.sim.goals[robot.index]
        msg = self._pose_stamped(goal, 0.0, self._stamp())
        msg.header.frame_id = self._frame(robot, 'odom_frame')
        robot.goal_pub.publish(msg)

    def _make_scan_template(self):
        c = self.sim.lidar_cfg
        return dict(angle_min=c.angle_min, angle_max=c.angle_max,
                    angle_increment=c.angle_increment, time_increment=0.0,
                    scan_time=self.v['control_period'], range_min=c.range_min,
                    range_max=c.range_max)

    def _messages(self, robot):
        """The robot's scan, odom and contact messages, built once and reused every step
        (constructing an Odometry costs more than filling one)."""
        if robot.msgs is None:
            scan = LaserScan(**self._scan_template)
            scan.header.frame_id = self._frame(robot, 'laser_frame')
            odom = Odometry()
            odom.header.frame_id = self._frame(robot, 'odom_frame')
            odom.child_frame_id = self._frame(robot, 'base_frame')
            contact = Contact()
            contact.header.frame_id = self._frame(robot, 'base_frame')
            robot.msgs = (scan, odom, contact)
        return robot.msgs

    def _publish(self, obs, only: _Robot | None = None):
        stamp = self._stamp()
        if only is None:
            self.clock_pub.publish(ClockMsg(clock=stamp))
        transforms = []
        for r in (self.robots if only is None else [only]):
            i = r.index
            scan, odom, contact = self._messages(r)
            scan.header.stamp = stamp
            ranges = array.array('f')
            ranges.frombytes(obs.scans[i].astype(np.float32).tobytes())
            scan.ranges = ranges
            r.scan_pub.publish(scan)

            x, y, theta = obs.poses[i].tolist()
            odom.header.stamp = stamp
            position, orientation = odom.pose.pose.position, odom.pose.pose.orientation
            position.x, position.y = x, y
            q = yaw_quaternion(theta)
            orientation.z, orientation.w = q[2], q[3]
            odom.twist.twist.linear.x, odom.twist.twist.angular.z = obs.twists[i].tolist()
            r.odom_pub.publish(odom)

            contact.header.stamp = stamp
            contact.in_contact = bool(obs.contact[i])
            contact.contact_count = int(obs.contact_count[i])
            contact.clearance = float(obs.clearance[i])
            r.contact_pub.publish(contact)

            if self.tf_pub is not None:
                tf = TransformStamped()
                tf.header.stamp = stamp
                tf.header.frame_id = odom.header.frame_id
                tf.child_frame_id = odom.child_frame_id
                tf.transform.translation.x, tf.transform.translation.y = x, y
                tf.transform.rotation.z, tf.transform.rotation.w = q[2], q[3]
                transforms.append(tf)
        if transforms:
            self.tf_pub.publish(TFMessage(transforms=transforms))

    def _publish_static_tf(self):
        if self.tf_static_pub is None:
            return
        transforms = []
        for r in self.robots:
            tf = TransformStamped()
            tf.header.stamp = self._stamp()
            tf.header.frame_id = self._frame(r, 'base_frame')
            tf.child_frame_id = self._frame(r, 'laser_frame')
            tf.transform.rotation.w = 1.0
            transforms.append(tf)
        self.tf_static_pub.publish(TFMessage(transforms=transforms))

    def summary(self) -> str:
        rejected = sum(r.rejected for r in self.robots)
        return (f'{self.sim.step_count} steps ({self.sim.time:.1f} s sim time), '
                f'{self.timeout_steps} after lockstep timeout, {rejected} command(s) rejected')


def main(args=None):
    shutdown.run(SimNode, 'sim', args)


if __name__ == '__main__':
    main()
