"""Clean shutdown for the simulator executables (rl_nav_agent has its own copy, so that
each package runs without the other): SIGINT and SIGTERM end the spin with the ROS context
still valid, so a node can log its summary, write its checkpoint and exit with code 0.

rclpy's own signal handler would shut the context down first (publishing or logging to
/rosout then fails), and raising from a Python signal handler can surface inside rclpy's
C++ code as an unrelated error; so both signals only set a flag, and spin() checks it
between callbacks (at least every 0.1 s).
"""

from __future__ import annotations

import signal

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.signals import SignalHandlerOptions

_requested = []


def _request(signum, frame):
    _requested.append(signum)


def requested() -> bool:
    return bool(_requested)


def init(args=None, context=None):
    rclpy.init(args=args, context=context, signal_handler_options=SignalHandlerOptions.NO)
    signal.signal(signal.SIGINT, _request)
    signal.signal(signal.SIGTERM, _request)


def spin(node, executor=None, until=None):
    """Spin node until SIGINT/SIGTERM, until() is true, or the context is shut down."""
    executor = executor or SingleThreadedExecutor(context=node.context)
    executor.add_node(node)
    try:
        while not _requested and node.context.ok() and not (until and until()):
            executor.spin_once(timeout_sec=0.1)
    finally:
        executor.remove_node(node)


def run(make_node, name: str, args=None):
    """A simulator executable's main: init, build the node, spin until a signal, log its
    summary() and shut down. A ValueError while building (bad parameters or world) is
    logged as fatal and exits with code 2."""
    init(args)
    node = None
    try:
        node = make_node()
        spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except ValueError as exc:       # includes WorldError
        rclpy.logging.get_logger(name).fatal(str(exc))
        raise SystemExit(2)
    finally:
        if node is not None:
            node.get_logger().info(node.summary())
            node.destroy_node()
        rclpy.try_shutdown()
