"""The messages a simulator node publishes, built from plain values (frames, poses, lidar
geometry); sim_base.py fills and publishes them."""

from __future__ import annotations

import array
import math

import numpy as np

from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import OccupancyGrid, Odometry
from sensor_msgs.msg import LaserScan

from rl_nav_msgs.msg import Contact

try:   # tf2_msgs is part of every ROS install, but not of the PyPI wheels
    from geometry_msgs.msg import TransformStamped
    from tf2_msgs.msg import TFMessage
except ImportError:
    TFMessage = TransformStamped = None


def yaw_quaternion(theta: float):
    return 0.0, 0.0, math.sin(theta / 2.0), math.cos(theta / 2.0)


def pose_stamped(frame: str, xy, theta: float, stamp) -> PoseStamped:
    msg = PoseStamped()
    msg.header.stamp, msg.header.frame_id = stamp, frame
    msg.pose.position.x, msg.pose.position.y = float(xy[0]), float(xy[1])
    (msg.pose.orientation.x, msg.pose.orientation.y, msg.pose.orientation.z,
     msg.pose.orientation.w) = yaw_quaternion(float(theta))
    return msg


def robot_messages(lidar, scan_time: float, frames: dict):
    """Reusable (scan, odom, contact) messages of one robot (building an Odometry costs
    more than filling one). frames: odom, base, laser frame ids."""
    scan = LaserScan(angle_min=lidar.angle_min, angle_max=lidar.angle_max,
                     angle_increment=lidar.angle_increment, time_increment=0.0,
                     scan_time=scan_time, range_min=lidar.range_min, range_max=lidar.range_max)
    scan.header.frame_id = frames['laser']
    odom = Odometry()
    odom.header.frame_id, odom.child_frame_id = frames['odom'], frames['base']
    contact = Contact()
    contact.header.frame_id = frames['base']
    return scan, odom, contact


def fill_odometry(odom: Odometry, stamp, pose, twist):
    odom.header.stamp = stamp
    position, orientation = odom.pose.pose.position, odom.pose.pose.orientation
    position.x, position.y = float(pose[0]), float(pose[1])
    q = yaw_quaternion(float(pose[2]))
    orientation.z, orientation.w = q[2], q[3]
    odom.twist.twist.linear.x, odom.twist.twist.angular.z = float(twist[0]), float(twist[1])


def transform(parent: str, child: str, pose, stamp):
    tf = TransformStamped()
    tf.header.stamp = stamp
    tf.header.frame_id, tf.child_frame_id = parent, child
    tf.transform.translation.x, tf.transform.translation.y = float(pose[0]), float(pose[1])
    q = yaw_quaternion(float(pose[2]))
    tf.transform.rotation.z, tf.transform.rotation.w = q[2], q[3]
    return tf


def occupancy_msg(cells, origin, resolution: float, frame: str, stamp) -> OccupancyGrid:
    """A room's occupancy grid (environment/occupancy.py's cells, rows from origin up)."""
    msg = OccupancyGrid()
    msg.header.frame_id = frame
    msg.header.stamp = stamp
    msg.info.map_load_time = stamp
    msg.info.resolution = float(resolution)
    msg.info.height, msg.info.width = cells.shape
    msg.info.origin.position.x, msg.info.origin.position.y = origin
    msg.info.origin.orientation.w = 1.0
    msg.data = array.array('b', cells.tobytes())
    return msg


def fill_reset_response(response, result, frame: str, stamp):
    """A ResetEpisode response for an accepted reset (environment/episode.py's result)."""
    response.success = True
    response.message = f"episode {result.episode_id} in '{result.world}' (seed {result.seed})"
    response.episode_id = result.episode_id
    response.seed = result.seed
    response.stamp = stamp
    response.start_pose = pose_stamped(frame, result.start[:2], result.start[2], stamp)
    response.goal_pose = pose_stamped(frame, result.goal, 0.0, stamp)
    return response


def fill_robot_messages(msgs, stamp, ranges, pose, twist, touch):
    """robot_messages' (scan, odom, contact) filled for one step: the ranges, the pose
    (x, y, theta) and twist (v, w), and touch (in_contact, contact_count, clearance)."""
    scan, odom, contact = msgs
    scan.header.stamp = stamp
    scan.ranges = array.array('f', np.asarray(ranges, np.float32).tobytes())
    fill_odometry(odom, stamp, pose, twist)
    contact.header.stamp = stamp
    contact.in_contact = bool(touch[0])
    contact.contact_count = int(touch[1])
    contact.clearance = float(touch[2])
    return msgs
