#!/usr/bin/env python3
"""Raw rclpy LaserScan <-> Twist ping-pong between two processes: the ceiling of a
lockstep loop over topics on this machine.

    pingpong.py server            # answers each Twist with a 360-beam LaserScan
    pingpong.py client --duration S   # answers each LaserScan with a Twist, prints JSON
"""

import argparse
import array
import json
import time

import rclpy
from geometry_msgs.msg import Twist
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import LaserScan

QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)


def server(node, args):
    pub = node.create_publisher(LaserScan, 'pp_scan', QOS)
    scan = LaserScan()
    scan.ranges = array.array('f', [1.0] * 360)

    started = [False]

    def on_twist(msg):
        started[0] = True
        pub.publish(scan)

    def kick():   # until the client is there and answers
        if not started[0]:
            pub.publish(scan)
    node.create_subscription(Twist, 'pp_cmd', on_twist, QOS)
    node.create_timer(0.2, kick)
    rclpy.spin(node)


def client(node, args):
    pub = node.create_publisher(Twist, 'pp_cmd', QOS)
    count, first = [0], [None]
    cmd = Twist()

    def on_scan(msg):
        if first[0] is None:
            first[0] = time.perf_counter()
        count[0] += 1
        pub.publish(cmd)
    node.create_subscription(LaserScan, 'pp_scan', on_scan, QOS)
    deadline = time.perf_counter() + args.duration
    while time.perf_counter() < deadline:
        rclpy.spin_once(node, timeout_sec=0.05)
    elapsed = time.perf_counter() - (first[0] or deadline)
    print(json.dumps({'round_trips': count[0], 'seconds': elapsed,
                      'rate': count[0] / elapsed if elapsed > 0 else 0.0}), flush=True)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('role', choices=['server', 'client'])
    ap.add_argument('--duration', type=float, default=5.0)
    args = ap.parse_args()
    rclpy.init()
    node = rclpy.create_node(f'pingpong_{args.role}')
    try:
        (server if args.role == 'server' else client)(node, args)
    except KeyboardInterrupt:
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == '__main__':
    main()
