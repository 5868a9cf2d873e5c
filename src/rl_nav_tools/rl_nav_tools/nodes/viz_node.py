"""viz_node: a live view of a headless run in Foxglove, over a local WebSocket.

    ros2 run rl_nav_tools viz_node                                  # one robot, port 8765
    ros2 run rl_nav_tools viz_node --ros-args -p robots:="['robot_0','robot_1']"

Then in the Foxglove app: Open connection -> Foxglove WebSocket -> ws://localhost:8765, and
add a 3D panel (fixed frame 'world') and a Log panel. Only the contract's topics are used
(docs/CONTRACT.md), so it works with any simulator:

  per robot <ns>/: odom (nav_msgs/Odometry), scan (sensor_msgs/LaserScan),
                   goal_pose (geometry_msgs/PoseStamped, latched), map (nav_msgs/
                   OccupancyGrid, latched; optional: sim_node and kinematic_sim offer it)
  episode_results (rl_nav_msgs/EpisodeResult)

and serves these channels (protobuf, Foxglove's schemas; JSON for the statistics):

  /scene          foxglove.SceneUpdate: each robot, its goal and its recent path
  /tf             foxglove.FrameTransforms: world -> each robot's odometry frame (rooms side
                  by side, layout_spacing apart)
  /<robot>/scan   foxglove.LaserScan, drawn from the robot's pose in its odometry frame
  /<robot>/map    foxglove.Grid of the room (field 'occupancy'), when the simulator offers it
  /episodes       foxglove.Log: one line per finished episode
  /episode_stats  JSON: episodes and success / collision / timeout rates of the last 100

Messages are sampled at publish_rate Hz of wall time (a simulator running many times faster
than real time would otherwise flood the viewer). The server binds to host (default
127.0.0.1: nothing leaves the machine); use 0.0.0.0 only on a trusted network.
"""

from __future__ import annotations

import collections
import time

import foxglove
import numpy as np
from foxglove.channels import (FrameTransformsChannel, GridChannel, LaserScanChannel,
                               LogChannel, SceneUpdateChannel)
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import OccupancyGrid, Odometry
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from sensor_msgs.msg import LaserScan

from rl_nav_agent.core import outcomes
from rl_nav_agent.core.inputs import odom_problem, scan_problem
from rl_nav_agent.core.observation import yaw_from_quaternion
from rl_nav_common.complaints import Complaints, kind_of
from rl_nav_common.node_main import run
from rl_nav_common.param_table import Param
from rl_nav_common.qos import LATCHED, STREAM, sensor_qos
from rl_nav_common.ros_params import declare_table
from rl_nav_msgs.msg import EpisodeResult
from rl_nav_tools.nodes.viz import scene

PARAMS = [
    Param('robots', [''], "Robot namespaces to show ('' = topics at the node's own "
          "namespace, e.g. ['robot_0', 'robot_1'] for sim_node with n_robots:=2)"),
    Param('host', '127.0.0.1', 'Address the WebSocket server binds to'),
    Param('port', 8765, 'WebSocket port (0 = any free port; the log says which)', low=0,
          high=65535),
    Param('publish_rate', 10.0, 'Scene, scan and transform messages per wall second',
          low=0.1, high=100.0),
    Param('path_length', 300, 'Poses kept of each robot\'s recent path', low=2),
    Param('robot_radius', 0.18, 'Radius the robots are drawn with, m', low=0.01),
    Param('layout_spacing', 10.0, 'Distance between the robots\' rooms in the world frame '
          '(each robot\'s odometry frame is placed on a grid), m', low=0.0),
    Param('warn_period', 5.0, 'Seconds between warnings of one kind about bad input', low=0.0),
    Param('map_period', 2.0, 'Wall seconds between re-sends of each room (viewers that join '
          'late get it then)', low=0.1),
]

STATS_SCHEMA = {'type': 'object', 'properties': {
    'episodes': {'type': 'integer'}, 'window': {'type': 'integer'},
    'success_rate': {'type': 'number'}, 'collision_rate': {'type': 'number'},
    'timeout_rate': {'type': 'number'}}}


class RobotView:
    """What the view knows of one robot."""

    def __init__(self, ns: str, path_length: int):
        self.ns = ns
        self.label = ns.strip('/') or 'robot'
        self.frame = None            # odometry frame, from the messages
        self.pose = None             # (x, y, yaw)
        self.goal = None
        self.path = collections.deque(maxlen=path_length)
        self.scan = None             # (ranges, angle_min, angle_increment, range_max, ns)
        self.grid = None             # foxglove Grid, re-sent every map_period
        self.stamp_ns = 0
        self.last_outcome = None


def _ns_topic(ns: str, name: str) -> str:
    ns = ns.strip('/')
    return f'{ns}/{name}' if ns else name


def _stamp_ns(header) -> int:
    return int(header.stamp.sec) * 1_000_000_000 + int(header.stamp.nanosec)


class VizNode(Node):
    def __init__(self):
        super().__init__('viz')
        self.p = p = declare_table(self, PARAMS)
        names = [str(n) for n in p['robots']] or ['']
        self.views = {n.strip('/'): RobotView(n, int(p['path_length'])) for n in names}
        self.fox = foxglove.Context()
        self.server = foxglove.start_server(name='rl_nav viz_node', host=p['host'],
                                            port=int(p['port']), context=self.fox)
        ctx = self.fox
        self.scene_channel = SceneUpdateChannel('/scene', context=ctx)
        self.tf_channel = FrameTransformsChannel('/tf', context=ctx)
        self.log_channel = LogChannel('/episodes', context=ctx)
        self.stats_channel = foxglove.Channel('/episode_stats', schema=STATS_SCHEMA,
                                              context=ctx)
        self.scan_channels, self.map_channels = {}, {}
        for key, view in self.views.items():
            self.scan_channels[key] = LaserScanChannel(f'/{view.label}/scan', context=ctx)
            self.map_channels[key] = GridChannel(f'/{view.label}/map', context=ctx)
            sensor = sensor_qos('best_effort')     # matches reliable and best-effort sources
            self.create_subscription(Odometry, _ns_topic(view.ns, 'odom'),
                                     lambda m, v=view: self._on_odom(v, m), sensor)
            self.create_subscription(LaserScan, _ns_topic(view.ns, 'scan'),
                                     lambda m, v=view: self._on_scan(v, m), sensor)
            self.create_subscription(PoseStamped, _ns_topic(view.ns, 'goal_pose'),
                                     lambda m, v=view: self._on_goal(v, m), LATCHED)
            self.create_subscription(OccupancyGrid, _ns_topic(view.ns, 'map'),
                                     lambda m, v=view: self._on_map(v, m), LATCHED)
        self.create_subscription(EpisodeResult, 'episode_results', self._on_result, STREAM)
        self.results = collections.deque(maxlen=100)
        self.episodes = 0
        self.rejected = 0
        self.complaints = Complaints(self.get_logger(), p['warn_period'])
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(1.0 / p['publish_rate'], self._publish, clock=steady)
        self.create_timer(p['map_period'], self._publish_maps, clock=steady)
        self.get_logger().info(
            f"Foxglove WebSocket on ws://{p['host']}:{self.server.port} showing "
            f"{', '.join(v.label for v in self.views.values())}")

    # ---- inputs ----------------------------------------------------------------------
    def _reject(self, what: str, why: str):
        self.rejected += 1
        self.complaints.warn(kind_of(what, why), f'{what} skipped: {why}')

    def _on_odom(self, view: RobotView, msg: Odometry):
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        problem, unit = odom_problem((p.x, p.y), (q.x, q.y, q.z, q.w))
        if problem:
            return self._reject(f'{view.label} odom', problem)
        yaw = yaw_from_quaternion(*unit)
        view.frame = msg.header.frame_id or view.frame or 'odom'
        view.pose = (p.x, p.y, yaw)
        if not view.path or np.hypot(view.path[-1][0] - p.x, view.path[-1][1] - p.y) > 0.02:
            if view.path and np.hypot(view.path[-1][0] - p.x, view.path[-1][1] - p.y) > 1.0:
                view.path.clear()                   # a jump: a new episode started
            view.path.append((p.x, p.y))
        view.stamp_ns = _stamp_ns(msg.header)

    def _on_scan(self, view: RobotView, msg: LaserScan):
        problem, _ = scan_problem(msg.ranges, msg.angle_min, msg.angle_max,
                                  msg.angle_increment, msg.range_min, msg.range_max,
                                  len(msg.intensities))
        if problem:
            return self._reject(f'{view.label} scan', problem)
        view.scan = (np.asarray(msg.ranges, np.float32), msg.angle_min, msg.angle_increment,
                     msg.range_max, _stamp_ns(msg.header))

    def _on_goal(self, view: RobotView, msg: PoseStamped):
        g = msg.pose.position
        if not np.all(np.isfinite([g.x, g.y])):
            return self._reject(f'{view.label} goal', 'non-finite goal')
        view.goal = (g.x, g.y)
        view.path.clear()
        view.last_outcome = None

    def _on_map(self, view: RobotView, msg: OccupancyGrid):
        info = msg.info
        if not (info.width > 0 and info.height > 0 and len(msg.data) == info.width * info.height
                and np.isfinite(info.resolution) and info.resolution > 0):
            return self._reject(f'{view.label} map', f'{info.width} x {info.height} cells, '
                                f'{len(msg.data)} values, resolution {info.resolution}')
        cells = np.asarray(msg.data, np.int8).reshape(info.height, info.width)
        origin = (info.origin.position.x, info.origin.position.y)
        frame = msg.header.frame_id or view.frame or 'odom'
        view.grid = scene.grid_message(frame, cells, origin, info.resolution,
                                       _stamp_ns(msg.header))
        self.map_channels[view.ns.strip('/')].log(view.grid)

    def _on_result(self, msg: EpisodeResult):
        name = outcomes.name(msg.outcome)
        self.episodes += 1
        self.results.append(name)
        view = self.views.get(msg.robot_id.strip('/')) or (
            next(iter(self.views.values())) if len(self.views) == 1 else None)
        if view is not None:
            view.last_outcome = name
        self.log_channel.log(scene.episode_log(msg.robot_id, name, msg.steps,
                                               msg.episode_return, msg.deterministic,
                                               _stamp_ns(msg.header)))
        n = len(self.results)
        self.stats_channel.log({'episodes': self.episodes, 'window': n,
                                'success_rate': self.results.count('goal') / n,
                                'collision_rate': self.results.count('collision') / n,
                                'timeout_rate': self.results.count('timeout') / n})

    # ---- outputs ---------------------------------------------------------------------
    def _publish(self):
        entities, frames = [], {}
        places = scene.layout(self.views, self.p['layout_spacing'])
        for key, view in self.views.items():
            if view.pose is None:
                continue
            frames[view.frame] = places[key]
            entities += scene.robot_entities(view.label, view.frame, view.pose, view.goal,
                                             list(view.path), self.p['robot_radius'],
                                             view.stamp_ns, view.last_outcome)
            if view.scan is not None:
                ranges, angle_min, increment, range_max, stamp_ns = view.scan
                self.scan_channels[key].log(scene.scan_message(
                    view.frame, view.pose, ranges, angle_min, increment, range_max, stamp_ns))
        if entities:
            self.scene_channel.log(scene.scene_update(entities))
            self.tf_channel.log(scene.frame_transforms(frames, time.time_ns()))

    def _publish_maps(self):
        for key, view in self.views.items():
            if view.grid is not None:
                self.map_channels[key].log(view.grid)

    def close(self) -> str:
        self.server.stop()
        return f'{self.episodes} episodes shown, {self.rejected} messages skipped'


def main(args=None):
    run(VizNode, 'viz', args)


if __name__ == '__main__':
    main()
