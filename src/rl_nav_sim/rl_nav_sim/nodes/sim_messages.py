"""The messages a simulator node publishes, built from plain values (frames, poses, lidar
geometry); sim_base.py fills and publishes them."""

from __future__ import annotations

import math

from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry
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
