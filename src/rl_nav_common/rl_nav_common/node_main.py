"""The main of every rl_nav executable: init, build the node, spin, shut down cleanly.

- SIGINT and SIGTERM end the spin with the ROS context still valid, so a node can log its
  summary, flush what it holds and write its checkpoint, then exit with code 0. rclpy's own
  handler would shut the context down first (publishing or logging then fails), and raising
  from a Python signal handler can surface inside rclpy's C++ code as an unrelated error;
  so both signals only set a flag, which spin() checks between callbacks (every 0.1 s).
- Exit codes: 0 after a signal or when the node says it has finished; 2 for a
  configuration error (a ConfigError, or a ValueError while the node is being built, which
  is when parameters, worlds and files are checked), logged with its reason and no
  traceback; 1 for anything else, with its traceback (a bug is not a configuration error).

A node may define `finished() -> bool` (spin ends when it is true) and `close() -> str`
(called once at the end, whatever happened; returns a summary line to log).
"""

from __future__ import annotations

import signal
import sys
import traceback

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.signals import SignalHandlerOptions

EXIT_OK, EXIT_BUG, EXIT_CONFIG = 0, 1, 2


class ConfigError(ValueError):
    """A configuration the node cannot run with; its message says which and why."""


_requested = []


def _request(signum, frame):
    _requested.append(signum)


def requested() -> bool:
    """True once SIGINT or SIGTERM arrived."""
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


def run(make_node, name: str, args=None) -> int:
    """An executable's main: returns (and exits with) the exit code described above."""
    init(args)
    node = None
    code = EXIT_OK
    logger = rclpy.logging.get_logger(name)
    try:
        try:
            node = make_node()
        except ValueError as exc:       # parameters, worlds and files are checked here
            raise ConfigError(str(exc)) from exc
        spin(node, until=getattr(node, 'finished', None))
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except ConfigError as exc:
        logger.fatal(str(exc))
        code = EXIT_CONFIG
    except Exception:                   # a bug: say where
        traceback.print_exc()
        code = EXIT_BUG
    finally:
        if node is not None:
            try:
                summary = node.close() if hasattr(node, 'close') else None
                if summary:
                    node.get_logger().info(summary)
            except Exception:
                traceback.print_exc()
                code = code or EXIT_BUG
            node.destroy_node()
        rclpy.try_shutdown()
    if code:
        sys.exit(code)
    return code
