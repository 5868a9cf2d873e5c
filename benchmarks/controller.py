#!/usr/bin/env python3
"""Trivial lockstep controller for benchmarks: answer every scan with a constant Twist.

    controller.py --robots N --duration S [--prefix robot_]
Prints one JSON line: scans answered per second (all robots together) over the last part
of the run (after the first scan, so start-up and discovery are not counted).
"""

import argparse
import json
import time

import rclpy
from geometry_msgs.msg import Twist
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import LaserScan


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--robots', type=int, default=1)
    ap.add_argument('--duration', type=float, default=5.0)
    ap.add_argument('--prefix', default='robot_')
    args = ap.parse_args()
    rclpy.init()
    node = rclpy.create_node('bench_controller')
    qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
    count = [0]
    first = [None]
    cmd = Twist()
    cmd.linear.x, cmd.angular.z = 0.2, 0.3
    for i in range(args.robots):
        ns = f'{args.prefix}{i}/' if args.robots > 1 else ''
        pub = node.create_publisher(Twist, ns + 'cmd_vel', qos)

        def on_scan(msg, pub=pub):
            if first[0] is None:
                first[0] = time.perf_counter()
            count[0] += 1
            pub.publish(cmd)
        node.create_subscription(LaserScan, ns + 'scan', on_scan, qos)
    deadline = time.perf_counter() + args.duration
    while time.perf_counter() < deadline:
        rclpy.spin_once(node, timeout_sec=0.05)
    elapsed = time.perf_counter() - (first[0] or deadline)
    print(json.dumps({'scans': count[0], 'seconds': elapsed,
                      'rate': count[0] / elapsed if elapsed > 0 else 0.0}), flush=True)
    node.destroy_node()
    rclpy.try_shutdown()


if __name__ == '__main__':
    main()
