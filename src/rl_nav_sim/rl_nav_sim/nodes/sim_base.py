"""What both simulator nodes share: the rl_nav simulator contract around a core.

Per robot (relative names; with several robots under their namespace):
  publishes  scan (sensor_msgs/LaserScan), odom (nav_msgs/Odometry),
             goal_pose (geometry_msgs/PoseStamped, reliable + transient local),
             map (nav_msgs/OccupancyGrid, transient local: the room's static obstacles, in
             the odometry frame; at start and at each reset that changes the room; publish_map),
             contact (rl_nav_msgs/Contact) when the node offers it
  subscribes cmd_vel (geometry_msgs/Twist, or TwistStamped with cmd_vel_type twist_stamped)
  serves     reset (rl_nav_msgs/ResetEpisode)
and /clock (rosgraph_msgs/Clock), /tf and /tf_static when tf2_msgs is installed.

The node owns time: every message is stamped from the core's step counter and /clock is
published once per step. In lockstep mode a step happens as soon as every robot has sent a
command since the last step (or lockstep_timeout wall seconds have passed); in realtime
mode on a steady-clock timer. A watchdog replaces a command older than cmd_timeout (sim s)
by zero velocity; a non-finite command stops the robot. Nothing sleeps. With any of the
perturbation parameters set (rl_nav_sim/perturbation.py), commands reach the core late,
slipping or rate-limited, and scans and odometry are published as a real robot's sensors
would report them; the contact topic stays the truth.

A subclass builds its core (`make_core`) and says how to step it, reset it and read one
robot's state from an observation; everything else is here.
"""

from __future__ import annotations

import math

import numpy as np
from geometry_msgs.msg import PoseStamped, Twist, TwistStamped
from nav_msgs.msg import OccupancyGrid, Odometry
from rclpy.clock import Clock, ClockType
from rclpy.event_handler import PublisherEventCallbacks
from rclpy.node import Node
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import LaserScan

from rl_nav_common.complaints import Complaints
from rl_nav_common.qos import COMMAND, LATCHED, SENSOR, sensor_qos
from rl_nav_common.ros_params import declare_table
from rl_nav_common.stamps import time_msg
from rl_nav_msgs.msg import Contact
from rl_nav_msgs.srv import ResetEpisode
from rl_nav_sim.environment.episode import ResetError, ResetResult
from rl_nav_sim.environment.occupancy import occupancy_grid
from rl_nav_sim.perturbation import PerturbationConfig, Perturber
from rl_nav_sim.environment.world import WorldError
from rl_nav_sim.nodes.sim_messages import (TFMessage, fill_reset_response, fill_robot_messages,
                                           occupancy_msg, pose_stamped, robot_messages,
                                           transform)


GROSS = 10.0                  # a command this many times the limits gets a warning


class SimRobot:
    """ROS endpoints and command bookkeeping of one simulated robot."""

    def __init__(self, index: int, namespace: str):
        self.index, self.ns = index, namespace
        self.command = (0.0, 0.0)
        self.fresh = False            # a command arrived since the last step
        self.last_command_ns = None   # sim time of the last valid command
        self.rejected = 0
        self.msgs = None              # reused scan, odom, contact messages
        self.scan_pub = self.odom_pub = self.contact_pub = self.goal_pub = None
        self.map_pub = None
        self.map_world = None         # the world whose grid map_pub last sent

    def connect(self, node: 'SimNodeBase', v: dict, contact: bool):
        """The robot's publishers, command subscription and reset service on node."""
        sensor = sensor_qos(v['sensor_qos'])
        self.scan_pub = node._publisher(LaserScan, self.ns + 'scan', sensor)
        self.odom_pub = node._publisher(Odometry, self.ns + 'odom', sensor)
        if contact:
            self.contact_pub = node._publisher(Contact, self.ns + 'contact', sensor)
        self.goal_pub = node._publisher(PoseStamped, self.ns + 'goal_pose', LATCHED)
        if v['publish_map']:
            self.map_pub = node._publisher(OccupancyGrid, self.ns + 'map', LATCHED)
        node.create_subscription(TwistStamped if v['cmd_vel_type'] == 'twist_stamped' else Twist,
                                 self.ns + 'cmd_vel', lambda m: node._on_cmd(self, m), COMMAND)
        node.create_service(ResetEpisode, self.ns + 'reset',
                            lambda q, s: node._on_reset(self, q, s))

    def take_command(self, msg, now_ns: int, complaints, max_v: float, max_w: float):
        """A cmd_vel message (Twist or TwistStamped) received at sim time now_ns: a
        non-finite one stops the robot, one GROSS times the limits is warned of (the core
        clamps it); both throttled through complaints."""
        twist = msg.twist if isinstance(msg, TwistStamped) else msg
        v, w = twist.linear.x, twist.angular.z
        if not (math.isfinite(v) and math.isfinite(w)):
            self.rejected += 1
            complaints.warn((self.ns, 'non-finite'), (
                f'{self.ns}cmd_vel: rejected non-finite command (v={v}, w={w}); robot '
                f'stopped ({self.rejected} rejected so far)'))
            v, w = 0.0, 0.0
        elif abs(v) > GROSS * max_v or abs(w) > GROSS * max_w:
            complaints.warn((self.ns, 'gross'), (
                f'{self.ns}cmd_vel: (v={v:g}, w={w:g}) is far beyond the limits '
                f'({max_v} m/s, {max_w} rad/s): clamped to them'))
        self.command, self.last_command_ns, self.fresh = (v, w), now_ns, True

    def publish_map(self, world, resolution: float, frame: str, stamp):
        """The robot's room as an occupancy grid, whenever its world changed, listened to or
        not: a subscriber that joins later gets the current one (transient local), never
        the room of an earlier episode."""
        if self.map_pub is None or world is self.map_world:
            return
        cells, origin = occupancy_grid(world, resolution)
        self.map_pub.publish(occupancy_msg(cells, origin, resolution, frame, stamp))
        self.map_world = world

    def messages(self, node: 'SimNodeBase'):
        """The robot's scan, odom and contact messages, made once and filled each step."""
        if self.msgs is None:
            self.msgs = robot_messages(
                node.sim.lidar_cfg, node.v['control_period'],
                {k: node._frame(self, f'{k}_frame') for k in ('odom', 'base', 'laser')})
        return self.msgs


class SimNodeBase(Node):
    """The node both simulators share. A subclass's parameter table must hold REQUIRED (the
    stepping, episode, frame, map and velocity parameters of common_params.py); the names
    of OPTIONAL it may leave out, and then the default given here applies."""
    contact_topic = True              # publish rl_nav_msgs/Contact
    REQUIRED = ('control_period', 'cmd_timeout', 'mode', 'lockstep_timeout', 'real_time_factor',
                'warn_period', 'publish_map', 'map_resolution', 'max_linear_velocity',
                'max_angular_velocity')
    OPTIONAL = {'robot_prefix': 'robot_', 'publish_tf': True, 'sensor_qos': 'reliable',
                'cmd_vel_type': 'twist', 'lidar_x_offset': 0.0}

    def __init__(self, name: str, table):
        missing = [n for n in self.REQUIRED if n not in {p.name for p in table}]
        if missing:
            raise TypeError(f'{type(self).__name__}: its parameter table lacks {missing}, '
                            'which SimNodeBase needs')
        super().__init__(name)
        # No per-publisher QoS-event handlers: each is one more entity the executor waits on
        # every step; subscribers still report incompatible QoS on their side.
        self._pub_events = PublisherEventCallbacks(use_default_callbacks=False)
        self.v = v = {**self.OPTIONAL, **declare_table(self, table)}
        self.complaints = Complaints(self.get_logger(), v['warn_period'])
        self.sim = self.make_core(v)
        perturbation = PerturbationConfig.from_values(v)
        self.perturber = (Perturber(perturbation, self.robot_count(), v['control_period'],
                                    np.random.default_rng([v.get('seed', 0), 3]))
                          if perturbation.active() else None)
        self.period_ns = int(round(v['control_period'] * 1e9))
        self.cmd_timeout_ns = int(round(v['cmd_timeout'] * 1e9))
        self.lockstep = v['mode'] == 'lockstep'
        n = self.robot_count()
        prefix = v['robot_prefix']
        self.robots = [SimRobot(i, f'{prefix}{i}/' if n > 1 else '') for i in range(n)]
        self.clock_pub = self._publisher(ClockMsg, '/clock', SENSOR)
        self.tf_pub = self.tf_static_pub = None
        if v['publish_tf'] and TFMessage is not None:
            self.tf_pub = self._publisher(TFMessage, '/tf', SENSOR)
            self.tf_static_pub = self._publisher(TFMessage, '/tf_static', LATCHED)
        for r in self.robots:
            r.connect(self, v, self.contact_topic)
        self.steady = Clock(clock_type=ClockType.STEADY_TIME)
        self._last_step_wall = self.steady.now().nanoseconds
        if self.lockstep:
            self.lockstep_timeout_ns = int(v['lockstep_timeout'] * 1e9)
            self.create_timer(v['lockstep_timeout'] / 4.0, self._on_watch, clock=self.steady)
        else:
            self.create_timer(v['control_period'] / v['real_time_factor'], self._advance,
                              clock=self.steady)
        self.timeout_steps = 0
        self._publish_static_tf()
        obs = self.sim.observe()
        for r in self.robots:
            self._publish_map(r)
            self._publish_goal(r)
        self._publish(obs)
        self.get_logger().info(
            f"{self.describe()}; tf {'on' if self.tf_pub else 'off (tf2_msgs not installed)'}"
            + (f'; perturbed: {perturbation.active()}' if self.perturber else ''))

    # ---- what a simulator node defines ------------------------------------------------
    def make_core(self, v: dict):
        raise NotImplementedError

    def robot_count(self) -> int:
        return 1

    def step_core(self, commands: np.ndarray, duration: float | None = None):
        """Advance one step with (robots, 2) commands (v, w); the new observation.
        duration: how long the robots move (a jittered period), None: control_period."""
        raise NotImplementedError

    def reset_core(self, index: int, **request) -> ResetResult:
        raise NotImplementedError

    def robot_state(self, obs, index: int):
        """(ranges, (x, y, theta), (v, w), (in_contact, contact_count, clearance), goal)."""
        raise NotImplementedError

    def world_of(self, index: int):
        """The World robot `index` is in now (for the map)."""
        raise NotImplementedError

    def describe(self) -> str:
        raise NotImplementedError

    # ---- time -------------------------------------------------------------------------
    def sim_time_ns(self) -> int:
        return self.sim.step_count * self.period_ns

    def _stamp(self):
        return time_msg(self.sim_time_ns())

    def _publisher(self, msg_type, topic, qos):
        return self.create_publisher(msg_type, topic, qos, event_callbacks=self._pub_events)

    # ---- commands and stepping ----------------------------------------------------------
    def _on_cmd(self, robot: SimRobot, msg):
        robot.take_command(msg, self.sim_time_ns(), self.complaints,
                           self.v['max_linear_velocity'], self.v['max_angular_velocity'])
        if self.lockstep and all(r.fresh for r in self.robots):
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
        if self.perturber is None:
            obs = self.step_core(commands)
        else:
            obs = self.step_core(self.perturber.commands(commands), self.perturber.duration())
        self._last_step_wall = self.steady.now().nanoseconds
        self._publish(obs)

    # ---- reset ------------------------------------------------------------------------
    def _on_reset(self, robot: SimRobot, request, response):
        try:
            result = self.reset_core(
                robot.index, seed=request.seed if request.use_seed else None,
                world=request.world or None,
                start=((request.start.x, request.start.y, request.start.theta)
                       if request.use_start else None),
                goal=(request.goal.x, request.goal.y) if request.use_goal else None)
        except (ResetError, WorldError) as exc:
            response.success, response.message = False, str(exc)
            self.get_logger().warning(f'{robot.ns}reset refused: {exc}')
            return response
        robot.command, robot.fresh, robot.last_command_ns = (0.0, 0.0), False, None
        fill_reset_response(response, result, self._frame(robot, 'odom_frame'), self._stamp())
        obs = self.sim.observe()
        if self.perturber is not None:           # nothing in flight, odometry exact again
            self.perturber.reset(robot.index, self.robot_state(obs, robot.index)[1])
        self._publish_map(robot)                 # before the goal: a planner that sees the
        self._publish_goal(robot, obs)           # new goal has the new map too, as a rule
        self._publish(obs, only=robot)           # first observation of the episode
        self._last_step_wall = self.steady.now().nanoseconds   # lockstep wait starts anew
        return response

    # ---- publishing -------------------------------------------------------------------
    def _frame(self, robot: SimRobot, key: str) -> str:
        return robot.ns + self.v[key]

    def _publish_goal(self, robot: SimRobot, obs=None):
        goal = self.robot_state(obs or self.sim.observe(), robot.index)[4]
        robot.goal_pub.publish(pose_stamped(self._frame(robot, 'odom_frame'), goal, 0.0,
                                            self._stamp()))

    def _publish_map(self, robot: SimRobot):
        robot.publish_map(self.world_of(robot.index), self.v['map_resolution'],
                          self._frame(robot, 'odom_frame'), self._stamp())

    def _publish(self, obs, only: SimRobot | None = None):
        stamp = self._stamp()
        if only is None:
            self.clock_pub.publish(ClockMsg(clock=stamp))
        transforms = []
        for r in (self.robots if only is None else [only]):
            ranges, pose, twist, touch, _ = self.robot_state(obs, r.index)
            if self.perturber is not None:       # what the robot's sensors report
                lidar = self.sim.lidar_cfg
                ranges = self.perturber.scan(r.index, ranges, lidar.angle_min,
                                             lidar.angle_increment)
                pose, twist = self.perturber.odometry(r.index, pose, twist)
            scan, odom, contact = fill_robot_messages(r.messages(self), stamp, ranges, pose,
                                                      twist, touch)
            r.scan_pub.publish(scan)
            r.odom_pub.publish(odom)
            if r.contact_pub is not None:
                r.contact_pub.publish(contact)
            if self.tf_pub is not None:
                transforms.append(transform(odom.header.frame_id, odom.child_frame_id, pose,
                                            stamp))
        if transforms:
            self.tf_pub.publish(TFMessage(transforms=transforms))

    def _publish_static_tf(self):
        if self.tf_static_pub is None:
            return
        offset = (self.v['lidar_x_offset'], 0.0, 0.0)
        self.tf_static_pub.publish(TFMessage(transforms=[
            transform(self._frame(r, 'base_frame'), self._frame(r, 'laser_frame'), offset,
                      self._stamp()) for r in self.robots]))

    def close(self) -> str:
        rejected = sum(r.rejected for r in self.robots)
        return (f'{self.sim.step_count} steps ({self.sim.time:.1f} s sim time), '
                f'{self.timeout_steps} after lockstep timeout, {rejected} command(s) rejected')
