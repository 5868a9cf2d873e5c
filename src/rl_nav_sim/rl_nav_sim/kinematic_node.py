"""kinematic_sim: the kinematic simulator (kinematic.py) behind the rl_nav simulator contract.

One robot per process, under the node's namespace (`--ros-args -r __ns:=/robot_0`);
for several robots stepped together use sim_node's n_robots.
  publishes  scan (sensor_msgs/LaserScan), odom (nav_msgs/Odometry),
             goal_pose (geometry_msgs/PoseStamped, reliable + transient local),
             contact (rl_nav_msgs/Contact) only with publish_contact:=true
  subscribes cmd_vel (geometry_msgs/Twist)
  serves     reset (rl_nav_msgs/ResetEpisode)
and /clock (rosgraph_msgs/Clock), /tf and /tf_static when tf2_msgs is installed.

Everything is stamped from the step counter. In lockstep mode a step happens when a
command arrives (or after lockstep_timeout wall seconds); in realtime mode on a timer.
"""

from __future__ import annotations

import array
import math

from builtin_interfaces.msg import Time
from geometry_msgs.msg import PoseStamped, Twist
from nav_msgs.msg import Odometry
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import (DurabilityPolicy, QoSProfile, ReliabilityPolicy,
                       qos_profile_sensor_data)
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import LaserScan

from rl_nav_msgs.msg import Contact
from rl_nav_msgs.srv import ResetEpisode
from rl_nav_sim import kinematic_params as KP
from rl_nav_sim import shutdown
from rl_nav_sim.kinematic import KinematicSim, ResetRefused
from rl_nav_sim.ros_params import declare_table
from rl_nav_sim.world import WorldError

try:   # tf2_msgs is part of every ROS install, but not of the PyPI wheels
    from geometry_msgs.msg import TransformStamped
    from tf2_msgs.msg import TFMessage
except ImportError:
    TFMessage = None

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
RELIABLE = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)


def _time(ns: int) -> Time:
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


class KinematicSimNode(Node):
    def __init__(self):
        super().__init__('kinematic_sim')
        self.v = v = declare_table(self, KP.PARAMS)
        self.sim = KinematicSim(v['world'], KP.kinematic_config(v), KP.lidar_config(v),
                                seed=v['seed'])
        self.period_ns = int(round(v['control_period'] * 1e9))
        self.cmd_timeout_ns = int(round(v['cmd_timeout'] * 1e9))
        sensor = RELIABLE if v['sensor_qos'] == 'reliable' else qos_profile_sensor_data
        self.clock_pub = self.create_publisher(ClockMsg, '/clock', RELIABLE)
        self.scan_pub = self.create_publisher(LaserScan, 'scan', sensor)
        self.odom_pub = self.create_publisher(Odometry, 'odom', sensor)
        self.goal_pub = self.create_publisher(PoseStamped, 'goal_pose', LATCHED)
        self.contact_pub = (self.create_publisher(Contact, 'contact', sensor)
                            if v['publish_contact'] else None)
        self.tf_pub = None
        if TFMessage is not None:
            self.tf_pub = self.create_publisher(TFMessage, '/tf', RELIABLE)
            self.create_publisher(TFMessage, '/tf_static', LATCHED).publish(
                TFMessage(transforms=[self._transform(v['base_frame'], v['laser_frame'],
                                                      (v['lidar_x_offset'], 0.0, 0.0))]))
        self.create_subscription(Twist, 'cmd_vel', self._on_cmd, 1)
        self.create_service(ResetEpisode, 'reset', self._on_reset)
        self.command = (0.0, 0.0)
        self.command_ns = None          # sim time of the last valid command
        self.rejected = 0
        self.timeout_steps = 0
        self.steady = Clock(clock_type=ClockType.STEADY_TIME)
        self._last_step = self.steady.now().nanoseconds
        if v['mode'] == 'realtime':
            self.create_timer(v['control_period'] / v['real_time_factor'], self._step,
                              clock=self.steady)
        else:
            self.create_timer(v['lockstep_timeout'] / 4.0, self._on_watch, clock=self.steady)
        self._publish_goal()
        self._publish(self.sim.observe())
        lc = self.sim.lidar_cfg
        self.get_logger().info(
            f"kinematic simulator in '{v['world']}' ({v['mode']}, {v['control_period']} s/"
            f'step); lidar {lc.beams} beams over {math.degrees(lc.fov):.0f} deg, '
            f"{lc.range_min}-{lc.range_max} m; contact topic "
            f"{'on' if self.contact_pub else 'off'}")

    def now_ns(self) -> int:
        return self.sim.step_count * self.period_ns

    # ---- commands and steps ---------------------------------------------------------
    def _on_cmd(self, msg: Twist):
        v, w = msg.linear.x, msg.angular.z
        if not (math.isfinite(v) and math.isfinite(w)):
            self.rejected += 1
            self.get_logger().warning(
                f'cmd_vel: rejected non-finite command (v={v}, w={w}); robot stopped '
                f'({self.rejected} rejected so far)', throttle_duration_sec=2.0)
            v = w = 0.0
        self.command, self.command_ns = (v, w), self.now_ns()
        if self.v['mode'] == 'lockstep':
            self._step()

    def _on_watch(self):
        timeout_ns = int(self.v['lockstep_timeout'] * 1e9)
        if self.steady.now().nanoseconds - self._last_step >= timeout_ns:
            self.timeout_steps += 1
            self._step()

    def _step(self):
        fresh = (self.command_ns is not None
                 and self.now_ns() - self.command_ns <= self.cmd_timeout_ns)
        v, w = self.command if fresh else (0.0, 0.0)
        obs = self.sim.step(v, w)
        self._last_step = self.steady.now().nanoseconds
        self._publish(obs)

    # ---- reset ----------------------------------------------------------------------
    def _on_reset(self, request, response):
        try:
            facts = self.sim.reset(
                seed=request.seed if request.use_seed else None, world=request.world or None,
                start=((request.start.x, request.start.y, request.start.theta)
                       if request.use_start else None),
                goal=(request.goal.x, request.goal.y) if request.use_goal else None)
        except (ResetRefused, WorldError) as exc:
            response.success, response.message = False, str(exc)
            self.get_logger().warning(f'reset refused: {exc}')
            return response
        self.command, self.command_ns = (0.0, 0.0), None
        stamp = _time(self.now_ns())
        response.success = True
        response.message = (f"episode {facts['episode_id']} in '{facts['world']}' "
                            f"(seed {facts['seed']})")
        response.episode_id, response.seed, response.stamp = (
            facts['episode_id'], facts['seed'], stamp)
        response.start_pose = self._pose(facts['start'], stamp)
        response.goal_pose = self._pose((*facts['goal'], 0.0), stamp)
        self._publish_goal()
        self._publish(self.sim.observe(), clock=False)   # first observation of the episode
        self._last_step = self.steady.now().nanoseconds
        return response

    # ---- messages -------------------------------------------------------------------
    def _pose(self, pose, stamp) -> PoseStamped:
        msg = PoseStamped()
        msg.header.stamp, msg.header.frame_id = stamp, self.v['odom_frame']
        msg.pose.position.x, msg.pose.position.y = float(pose[0]), float(pose[1])
        msg.pose.orientation.z = math.sin(pose[2] / 2.0)
        msg.pose.orientation.w = math.cos(pose[2] / 2.0)
        return msg

    def _publish_goal(self):
        self.goal_pub.publish(self._pose((*self.sim.goal, 0.0), _time(self.now_ns())))

    def _transform(self, parent, child, pose, stamp=None):
        tf = TransformStamped()
        if stamp is not None:
            tf.header.stamp = stamp
        tf.header.frame_id, tf.child_frame_id = parent, child
        tf.transform.translation.x, tf.transform.translation.y = pose[0], pose[1]
        tf.transform.rotation.z = math.sin(pose[2] / 2.0)
        tf.transform.rotation.w = math.cos(pose[2] / 2.0)
        return tf

    def _publish(self, obs, clock: bool = True):
        v, lc = self.v, self.sim.lidar_cfg
        stamp = _time(self.now_ns())
        if clock:
            self.clock_pub.publish(ClockMsg(clock=stamp))
        scan = LaserScan(angle_min=lc.angle_min, angle_max=lc.angle_max,
                         angle_increment=lc.angle_increment, scan_time=v['control_period'],
                         range_min=lc.range_min, range_max=lc.range_max)
        scan.header.stamp, scan.header.frame_id = stamp, v['laser_frame']
        scan.ranges = array.array('f', obs.scan.tobytes())
        self.scan_pub.publish(scan)
        odom = self._odometry(obs, stamp)
        self.odom_pub.publish(odom)
        if self.contact_pub is not None:
            contact = Contact(in_contact=bool(obs.contact),
                              clearance=float(max(self.sim.clearance([obs.pose[:2]])[0]
                                                  - self.sim.config.radius, 0.0)))
            contact.header.stamp, contact.header.frame_id = stamp, v['base_frame']
            self.contact_pub.publish(contact)
        if self.tf_pub is not None:
            self.tf_pub.publish(TFMessage(transforms=[
                self._transform(v['odom_frame'], v['base_frame'], obs.pose, stamp)]))

    def _odometry(self, obs, stamp) -> Odometry:
        odom = Odometry()
        odom.header.stamp, odom.header.frame_id = stamp, self.v['odom_frame']
        odom.child_frame_id = self.v['base_frame']
        pose = odom.pose.pose
        pose.position.x, pose.position.y = float(obs.pose[0]), float(obs.pose[1])
        pose.orientation.z = math.sin(obs.pose[2] / 2.0)
        pose.orientation.w = math.cos(obs.pose[2] / 2.0)
        odom.twist.twist.linear.x, odom.twist.twist.angular.z = map(float, obs.twist)
        return odom

    def summary(self) -> str:
        return (f'{self.sim.step_count} steps ({self.sim.time:.1f} s sim time), '
                f'{self.timeout_steps} after lockstep timeout, {self.rejected} command(s) '
                'rejected')


def main(args=None):
    shutdown.run(KinematicSimNode, 'kinematic_sim', args)


if __name__ == '__main__':
    main()
