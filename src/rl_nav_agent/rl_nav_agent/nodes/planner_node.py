"""planner_node: a global plan from the map to the goal, for the agent to follow.

  subscribes map (nav_msgs/OccupancyGrid, reliable + transient local: what the simulators
             publish with publish_map, or a map server), goal_pose (geometry_msgs/
             PoseStamped, latched), odom (nav_msgs/Odometry, any reliability)
  publishes  plan (nav_msgs/Path, reliable + transient local), in the map's frame

map -> planner_node -> plan -> agent_node (plan_lookahead) -> cmd_vel: the shape of a Nav2
stack, with the learned policy as the local controller. A new map or goal recomputes the
cost field (core/plan.py's GridPlanner) and plans from the next odometry (the plan is
stamped with it: the agent takes no plan made before its episode began); every
replan_period of odometry time the plan is made again from where the robot is. When no
plan can be made (the goal outside the map or in an obstacle, no free path), the reason is
logged and an empty plan published, so the agent steers for the goal itself. Goals must
be in the map's frame (no tf2 here).
"""

from __future__ import annotations

import math

import numpy as np
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import OccupancyGrid, Odometry, Path
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data

from rl_nav_common.complaints import Complaints, kind_of
from rl_nav_common.node_main import run
from rl_nav_common.param_table import Param
from rl_nav_common.qos import LATCHED
from rl_nav_common.ros_params import declare_table
from rl_nav_common.stamps import stamp_ns, time_msg
from rl_nav_agent.core.plan import GridPlanner
from rl_nav_agent.nodes.messages import grid_problem

PARAMS = [
    Param('robot_radius', 0.18, "The footprint's radius, m: plans keep it plus a 6 cm "
          'margin clear of the map\'s obstacles', low=0.0),
    Param('resolution', 0.1, 'Planning cell size, m (the map is pooled up to it: finer is '
          'slower)', low=1e-3),
    Param('replan_period', 1.0, 'Plan again from the robot every this many seconds of '
          'odometry time, s', low=0.0),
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
        self.ready = False           # a cost field to the goal on this map
        self.last_plan_ns = None     # odometry stamp of the last plan
        self.plan_pub = self.create_publisher(Path, 'plan', LATCHED)
        self.create_subscription(OccupancyGrid, 'map', self._on_map, LATCHED)
        self.create_subscription(PoseStamped, 'goal_pose', self._on_goal, LATCHED)
        self.create_subscription(Odometry, 'odom', self._on_odom, qos_profile_sensor_data)
        self.get_logger().info(
            f"planning on {self.resolve_topic_name('map')} for a {self.p['robot_radius']} m "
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
        self.goal = xy
        self._prepare()

    def _prepare(self):
        """A cost field for the current map and goal; the plan follows from the next odometry."""
        self.ready = False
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
            return
        t = stamp_ns(msg.header.stamp)
        if self.ready and (self.last_plan_ns is None or t < self.last_plan_ns
                           or t - self.last_plan_ns >= self.p['replan_period'] * 1e9):
            self._plan((position.x, position.y), t)

    def _plan(self, xy, t: int):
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
