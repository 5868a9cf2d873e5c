"""planner_node: a global plan from the map to the goal, for the agent to follow.

  subscribes map (nav_msgs/OccupancyGrid, reliable + transient local: what the simulators
             publish with publish_map, or a map server; map_source 'map'), or
             scan (sensor_msgs/LaserScan, any reliability; map_source 'scans'),
             goal_pose (geometry_msgs/PoseStamped, latched), odom (nav_msgs/Odometry, any
             reliability)
  publishes  plan (nav_msgs/Path, reliable + transient local), in the map's frame (with
             scans, odometry's)

map -> planner_node -> plan -> agent_node (plan_lookahead) -> cmd_vel: the shape of a Nav2
stack, with the learned policy as the local controller. A new map or goal recomputes the
cost field (core/plan.py's GridPlanner) and plans from the next odometry (the plan is
stamped with it: the agent takes no plan made before its episode began); every
replan_period of odometry time the plan is made again from where the robot is.

With map_source 'scans' there is no map: each scan is added, at the odometry of its stamp,
to a grid of the node's own (core/scan_map.py: a box about the robot and the goal, unknown
space free), begun at the first odometry stamped from the goal's stamp on (a simulator's
reset stamps its new goal: what came before was the last episode's; a goal stamped 0, or
far ahead of odometry in another clock, takes what comes next). Scans stamped at the goal's
stamp are not drawn: a reset publishes the new episode's first scan and odometry at the
stamp of the old one's last, and either may arrive first (the old maze's walls would be
drawn into the new one). The plan made at the goal's stamp is made again at the next
odometry, from where the robot is for certain. The grid is begun again when odometry goes
back in time (a reset), and grown, keeping what it holds, when the robot nears the box's
edge. Each plan is made on what the robot has seen so far: round the dead ends it has met,
straight through what it has not (the lidar taken to sit at the odometry frame's child,
the robot's centre, as in both simulators).

When no plan can be made (the goal outside the map or in an obstacle, no free path), the
reason is logged and an empty plan published, so the agent steers for the goal itself.
Goals must be in the map's frame (no tf2 here).
"""

from __future__ import annotations

import math

import numpy as np
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import OccupancyGrid, Odometry, Path
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data
from sensor_msgs.msg import LaserScan

from rl_nav_common.complaints import Complaints, kind_of
from rl_nav_common.node_main import run
from rl_nav_common.param_table import Param
from rl_nav_common.qos import LATCHED
from rl_nav_common.ros_params import declare_table
from rl_nav_common.stamps import stamp_ns, time_msg
from rl_nav_agent.core.inputs import odom_problem, scan_problem
from rl_nav_agent.core.observation import yaw_from_quaternion
from rl_nav_agent.core.plan import GridPlanner
from rl_nav_agent.core.scan_map import ScanMap
from rl_nav_agent.core.step_sync import LatestSync
from rl_nav_agent.nodes.messages import grid_problem

SCAN_ODOM_GAP_NS = 50_000_000      # a scan is drawn at odometry stamped at most this apart
CLOCKS_APART_NS = 10_000_000_000   # a goal stamped this far after odometry: another clock

PARAMS = [
    Param('robot_radius', 0.18, "The footprint's radius, m: plans keep it plus a 6 cm "
          'margin clear of the map\'s obstacles', low=0.0),
    Param('resolution', 0.1, 'Planning cell size, m (the map is pooled up to it: finer is '
          'slower)', low=1e-3),
    Param('replan_period', 1.0, 'Plan again from the robot every this many seconds of '
          'odometry time, s', low=0.0),
    Param('map_source', 'map', "What plans are made on: 'map' (the map topic) or 'scans' "
          '(a grid built from scan and odom, no map needed: see above)',
          choices=('map', 'scans')),
    Param('warn_period', 5.0, 'Seconds between warnings of one kind (bad maps, goals, no '
          'path)', low=0.0),
]


class PlannerNode(Node):
    def __init__(self):
        super().__init__('planner')
        self.p = declare_table(self, PARAMS)
        self.complaints = Complaints(self.get_logger(), self.p['warn_period'])
        self.planner = None          # GridPlanner of the last map
        self.frame = ''              # the last map's frame: goals and plans are in it
        self.goal = None
        self.goal_ns = 0             # the goal's stamp: with scans, older scans are not its
        self.ready = False           # a cost field to the goal on this map
        self.last_plan_ns = None     # odometry stamp of the last plan
        self.scans = self.p['map_source'] == 'scans'
        self.grid = None             # with scans: the ScanMap for this goal
        self.pose = None             # with scans: the last odometry's (x, y), stamp
        self.sync = LatestSync(lambda: False, SCAN_ODOM_GAP_NS)   # scans with their odometry
        self.plan_pub = self.create_publisher(Path, 'plan', LATCHED)
        if self.scans:
            self.create_subscription(LaserScan, 'scan', self._on_scan, qos_profile_sensor_data)
        else:
            self.create_subscription(OccupancyGrid, 'map', self._on_map, LATCHED)
        self.create_subscription(PoseStamped, 'goal_pose', self._on_goal, LATCHED)
        self.create_subscription(Odometry, 'odom', self._on_odom, qos_profile_sensor_data)
        source = 'scan' if self.scans else 'map'
        self.get_logger().info(
            f"planning on {self.resolve_topic_name(source)} for a {self.p['robot_radius']} m "
            f"robot, every {self.p['replan_period']} s on {self.resolve_topic_name('plan')}")

    def _warn(self, what: str, problem: str):
        self.complaints.warn(kind_of(what, problem, ''), f'{what}: {problem}')

    def _on_map(self, msg: OccupancyGrid):
        problem = grid_problem(msg)
        if problem:
            self._warn('map', problem + ': skipped')
            return
        info = msg.info
        cells = np.asarray(msg.data, np.int8).reshape(info.height, info.width)
        self.planner = GridPlanner(cells, (info.origin.position.x, info.origin.position.y),
                                   info.resolution, self.p['robot_radius'],
                                   self.p['resolution'])
        self.frame = msg.header.frame_id
        self._prepare()

    def _on_goal(self, msg: PoseStamped):
        xy = (msg.pose.position.x, msg.pose.position.y)
        if not all(math.isfinite(v) for v in xy):
            self._warn('goal_pose', 'position is not finite: skipped')
            return
        if self.frame and msg.header.frame_id != self.frame:
            self._warn('goal_pose', f"frame '{msg.header.frame_id}' is not the map's "
                       f"'{self.frame}' (no tf2 here): skipped")
            return
        self.goal, self.goal_ns = xy, stamp_ns(msg.header.stamp)
        self._prepare()

    def _on_scan(self, msg: LaserScan):
        self._add_scan(self.sync.add('scan', stamp_ns(msg.header.stamp), msg))

    def _add_scan(self, step: dict | None):
        """A scan with its odometry (core/step_sync.py's LatestSync) into this goal's grid."""
        if step is None or self.grid is None:
            return
        scan, odom = step['scan'], step['odom']
        if stamp_ns(scan.header.stamp) <= self.goal_ns:    # the last episode's, or, at
            return                                          # the goal's stamp, either's
        problem, _ = scan_problem(scan.ranges, scan.angle_min, scan.angle_max,
                                  scan.angle_increment, scan.range_min, scan.range_max)
        if problem:
            self._warn('scan', problem + ': skipped')
            return
        o, q = odom.pose.pose.position, odom.pose.pose.orientation
        problem, q = odom_problem((o.x, o.y), (q.x, q.y, q.z, q.w))
        if problem:
            self._warn('odom', problem + ': skipped')
            return
        pose = (o.x, o.y, yaw_from_quaternion(*q))
        self.grid.add(np.asarray(scan.ranges, float), scan.angle_min, scan.angle_increment,
                      scan.range_max, pose)

    def _prepare(self):
        """A cost field for the current map and goal; the plan follows from the next odometry."""
        self.ready = False
        if self.scans:          # a grid of its own, begun at the next odometry
            self.grid, self.ready, self.last_plan_ns = None, self.goal is not None, None
            return
        if self.planner is None or self.goal is None:
            return
        problem = self.planner.set_goal(self.goal)
        if problem:
            self._warn('plan', problem + ': no plan (the agent steers for the goal)')
            self._publish(np.zeros((0, 2)), 0)
            return
        self.ready = True
        self.last_plan_ns = None     # plan from the next odometry, not from the last pose:
        #                              after a reset that was the previous episode's

    def _on_odom(self, msg: Odometry):
        position = msg.pose.pose.position
        if not (math.isfinite(position.x) and math.isfinite(position.y)):
            self._warn('odom', 'position is not finite: skipped')
            return
        t = stamp_ns(msg.header.stamp)
        if self.scans:
            if self.pose is not None and t < self.pose[1]:
                self.grid = None                      # back in time: a reset
            self.pose, self.frame = ((position.x, position.y), t), msg.header.frame_id
            if self.goal is not None and self.goal_ns - t > CLOCKS_APART_NS:
                self._warn('goal_pose', f'stamped {(self.goal_ns - t) * 1e-9:.0f} s after '
                           'the odometry (another clock?): taken from now on')
                self.goal_ns = t
            if self.goal is None or t < self.goal_ns:    # before the goal: the last episode
                return
            if self.grid is None:
                self.grid = ScanMap.around(self.pose[0], self.goal,
                                           resolution=self.p['resolution'])
                self.last_plan_ns = None
            else:
                self.grid.cover(self.pose[0])       # a robot near the box's edge: grown
            self._add_scan(self.sync.add('odom', t, msg))
        if self.ready and (self.last_plan_ns is None or t < self.last_plan_ns
                           or self.last_plan_ns <= self.goal_ns < t
                           or t - self.last_plan_ns >= self.p['replan_period'] * 1e9):
            self._plan((position.x, position.y), t)

    def _plan(self, xy, t: int):
        if self.scans:
            points, problem = self.grid.plan(self.goal, xy, self.p['robot_radius'])
            if problem:
                self._warn('plan', problem + ': no plan (the agent steers for the goal)')
                self._publish(points, t)
                return
        else:
            points = self.planner.plan(xy)
        if len(points) == 0:
            self._warn('plan', f'no free path from ({xy[0]:.2f}, {xy[1]:.2f}) to the goal '
                       f'({self.goal[0]:.2f}, {self.goal[1]:.2f})')
        self._publish(points, t)

    def _publish(self, points: np.ndarray, t: int):
        msg = Path()
        msg.header.frame_id = self.frame
        msg.header.stamp = time_msg(int(t))
        for x, y in points:
            pose = PoseStamped()
            pose.header = msg.header
            pose.pose.position.x, pose.pose.position.y = float(x), float(y)
            pose.pose.orientation.w = 1.0
            msg.poses.append(pose)
        self.plan_pub.publish(msg)
        self.last_plan_ns = t


def main(args=None) -> int:
    return run(PlannerNode, 'planner', args)


if __name__ == '__main__':
    main()
