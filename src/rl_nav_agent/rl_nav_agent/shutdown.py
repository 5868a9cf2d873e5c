"""Clean shutdown for our executables: SIGINT and SIGTERM end the spin with the ROS context
still valid, so a node can log its summary, write its checkpoint and exit with code 0.

rclpy's own signal handler would shut the context down first (publishing or logging to
/rosout then fails), so it is disabled and both signals raise KeyboardInterrupt instead.
"""

from __future__ import annotations

import signal

import rclpy
from rclpy.signals import SignalHandlerOptions


def _interrupt(signum, frame):
    raise KeyboardInterrupt


def init(args=None, context=None):
    rclpy.init(args=args, context=context, signal_handler_options=SignalHandlerOptions.NO)
    signal.signal(signal.SIGINT, _interrupt)
    signal.signal(signal.SIGTERM, _interrupt)
