#!/usr/bin/env python3
"""A small `ros2` for the pip set-up, which has no ros2cli wheel: the verbs rl_nav's docs use.

    ros2 run <package> <executable> [args...]   the executable under <prefix>/lib/<package>/
                                                (AMENT_PREFIX_PATH, as ros2 run finds it)
    ros2 topic list [-t]                        topics on this ROS domain (and their types)
    ros2 topic echo <topic> [--once] [-n N]     its messages as YAML-like text
    ros2 topic hz <topic> [--window S]          its rate over S seconds (default 5)
    ros2 topic pub [--once] <topic> <type> <yaml> [--qos-durability transient_local]
                                                a message from YAML, as ros2cli's pub
                                                (with --once: after a subscriber matched)
    ros2 bag info <bag>                         a rosbag2 bag (sqlite3 or MCAP): its topics,
                                                types, message counts and duration (rosbags)
    ros2 launch ...                             not available: the launch package has no
                                                wheel (the message says what to run instead)

env.sh puts it on PATH in the pip set-up only; a real ROS 2 install keeps its own `ros2`.
tests/test_ros2_shim.py runs each verb (topic pub: tests/test_deploy_doc.py, as docs/DEPLOY.md
uses it).
"""

from __future__ import annotations

import argparse
import importlib
import os
import pathlib
import sys
import time


def run(argv) -> int:
    from rl_nav_tools.run.launcher import find_executable    # the lookup ros2 run makes
    if len(argv) < 2:
        raise SystemExit('usage: ros2 run <package> <executable> [args...]')
    try:
        exe = find_executable(argv[0], argv[1])
    except FileNotFoundError as exc:
        raise SystemExit(f'ros2 run: {exc}') from None
    os.execv(str(exe), [str(exe), *argv[2:]])
    return 1   # not reached


def message_class(type_name: str):
    """rl_nav_msgs/msg/Transition -> the class (ValueError for another form)."""
    parts = type_name.split('/')
    if len(parts) != 3:
        raise ValueError(f'not a message type: {type_name!r}')
    return getattr(importlib.import_module(f'{parts[0]}.{parts[1]}'), parts[2])


def as_text(msg, indent: str = '') -> str:
    """A message as YAML-like lines (arrays longer than 8 shortened, as ros2 topic echo
    does with --no-arr, but with the first values and the length)."""
    lines = []
    for field in msg.get_fields_and_field_types():
        value = getattr(msg, field)
        if hasattr(value, 'get_fields_and_field_types'):
            lines.append(f'{indent}{field}:')
            lines.append(as_text(value, indent + '  '))
        elif isinstance(value, (list, tuple)) or hasattr(value, 'tolist'):
            items = list(value)
            if items and hasattr(items[0], 'get_fields_and_field_types'):
                lines.append(f'{indent}{field}: [{len(items)} messages]')
            else:
                shown = ', '.join(repr(v) if isinstance(v, str) else f'{v}'
                                  for v in items[:8])
                more = f', ... ({len(items)} values)' if len(items) > 8 else ''
                lines.append(f'{indent}{field}: [{shown}{more}]')
        else:
            lines.append(f'{indent}{field}: {value!r}' if isinstance(value, str)
                         else f'{indent}{field}: {value}')
    return '\n'.join(lines)


def fill(msg, values, path: str = ''):
    """Set msg's fields from a mapping (nested messages from nested mappings); SystemExit
    naming a field the type does not have."""
    if not isinstance(values, dict):
        raise SystemExit(f'ros2 topic pub: {path or "the message"} must be a mapping, '
                         f'got {values!r}')
    for key, value in values.items():
        if key not in msg.get_fields_and_field_types():
            raise SystemExit(f'ros2 topic pub: {type(msg).__name__} has no field '
                             f'{path + key!r}')
        current = getattr(msg, key)
        if hasattr(current, 'get_fields_and_field_types'):
            fill(current, value, f'{path}{key}.')
        else:
            setattr(msg, key, float(value) if isinstance(current, float) else value)
    return msg


class Graph:
    """An rclpy node on this domain for the topic verbs (discovery takes a moment)."""

    def __init__(self):
        import rclpy
        from rclpy.node import Node
        self.rclpy = rclpy
        rclpy.init()
        self.node = Node(f'ros2_shim_{os.getpid()}')

    def spin(self, seconds: float):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.rclpy.spin_once(self.node, timeout_sec=min(0.1, max(end - time.monotonic(), 0)))

    def topic_type(self, topic: str, wait: float = 5.0) -> str:
        end = time.monotonic() + wait
        while True:
            types = dict(self.node.get_topic_names_and_types())
            if topic in types:
                return types[topic][0]
            if time.monotonic() > end:
                raise SystemExit(f'ros2 topic: no publisher of {topic} seen in {wait:g} s on '
                                 f"ROS_DOMAIN_ID {os.environ.get('ROS_DOMAIN_ID', '0')}")
            self.spin(0.2)

    def subscribe(self, topic: str, callback):
        """With the QoS its publisher offers, as rosbag2 records: a latched topic's last
        message arrives, a best-effort one matches."""
        from rclpy.qos import QoSProfile
        kind = message_class(self.topic_type(topic))
        offered = [i.qos_profile for i in self.node.get_publishers_info_by_topic(topic)]
        qos = QoSProfile(depth=10)
        if offered:
            qos.reliability, qos.durability = offered[0].reliability, offered[0].durability
        return self.node.create_subscription(kind, topic, callback, qos)

    def close(self):
        self.node.destroy_node()
        self.rclpy.try_shutdown()


def topic(argv) -> int:
    ap = argparse.ArgumentParser(prog='ros2 topic')
    sub = ap.add_subparsers(dest='verb', required=True)
    ls = sub.add_parser('list')
    ls.add_argument('-t', '--show-types', action='store_true')
    ls.add_argument('--wait', type=float, default=2.0, help='discovery time, s')
    echo = sub.add_parser('echo')
    echo.add_argument('topic')
    echo.add_argument('--once', action='store_true')
    echo.add_argument('-n', type=int, default=0, help='stop after N messages')
    hz = sub.add_parser('hz')
    hz.add_argument('topic')
    hz.add_argument('--window', type=float, default=5.0, help='seconds to count over')
    pub = sub.add_parser('pub')
    pub.add_argument('topic')
    pub.add_argument('type', help='e.g. geometry_msgs/msg/PoseStamped')
    pub.add_argument('values', nargs='?', default='{}', help='the fields, as YAML')
    pub.add_argument('--once', action='store_true', help='publish one message and exit '
                     '(once a subscriber has matched, at most --wait s)')
    pub.add_argument('--rate', type=float, default=1.0, help='Hz without --once')
    pub.add_argument('--qos-durability', choices=('volatile', 'transient_local'),
                     default='volatile')
    pub.add_argument('--wait', type=float, default=5.0)
    args = ap.parse_args(argv)
    graph = Graph()
    try:
        if args.verb == 'list':
            graph.spin(args.wait)
            for name, types in sorted(graph.node.get_topic_names_and_types()):
                print(f"{name} [{', '.join(types)}]" if args.show_types else name)
        elif args.verb == 'echo':
            limit = 1 if args.once else args.n
            seen = []

            def show(msg):
                seen.append(1)
                print(as_text(msg), '---', sep='\n', flush=True)
            graph.subscribe(args.topic, show)
            while not limit or len(seen) < limit:
                graph.spin(0.1)
        elif args.verb == 'pub':
            import yaml
            from rclpy.qos import DurabilityPolicy, QoSProfile
            try:
                kind = message_class(args.type)
            except (ValueError, ImportError, AttributeError) as exc:
                raise SystemExit(f'ros2 topic pub: {args.type}: {exc}') from None
            msg = fill(kind(), yaml.safe_load(args.values) or {})
            qos = QoSProfile(depth=10, durability=DurabilityPolicy.TRANSIENT_LOCAL
                             if args.qos_durability == 'transient_local'
                             else DurabilityPolicy.VOLATILE)
            publisher = graph.node.create_publisher(kind, args.topic, qos)
            end = time.monotonic() + args.wait
            while publisher.get_subscription_count() == 0 and time.monotonic() < end:
                graph.spin(0.1)
            sent = 0
            while True:
                publisher.publish(msg)
                sent += 1
                print(f'publishing #{sent}: {args.type}', flush=True)
                if args.once:
                    graph.spin(1.0)          # time for a reliable delivery
                    break
                graph.spin(1.0 / args.rate)
        else:
            stamps = []
            graph.subscribe(args.topic, lambda _: stamps.append(time.monotonic()))
            graph.spin(args.window)
            if len(stamps) < 2:
                print(f'{args.topic}: {len(stamps)} message(s) in {args.window:g} s')
            else:
                rate = (len(stamps) - 1) / (stamps[-1] - stamps[0])
                print(f'{args.topic}: average rate {rate:.3f} Hz over {len(stamps)} messages '
                      f'({args.window:g} s)')
    except KeyboardInterrupt:
        pass
    finally:
        graph.close()
    return 0


def bag(argv) -> int:
    ap = argparse.ArgumentParser(prog='ros2 bag')
    sub = ap.add_subparsers(dest='verb', required=True)
    info = sub.add_parser('info')
    info.add_argument('path')
    args = ap.parse_args(argv)
    from rosbags.highlevel import AnyReader
    path = pathlib.Path(args.path)
    if not path.exists():
        raise SystemExit(f'ros2 bag info: {path} does not exist')
    # a bag, or a folder of splits (what recorder_node and the demonstrations write)
    bags = [path] if (path / 'metadata.yaml').exists() else sorted(
        p.parent for p in path.glob('*/metadata.yaml'))
    if not bags:
        raise SystemExit(f'ros2 bag info: {path} is not a rosbag2 bag (no metadata.yaml) '
                         'nor a folder of bags')
    for one in bags:
        try:
            with AnyReader([one]) as reader:
                count = reader.message_count
                span = (reader.end_time - reader.start_time) / 1e9 if count else 0.0
                print(f'Files:        {one}')
                print(f'Duration:     {span:.3f} s')
                print(f'Messages:     {count}')
                print('Topic information:')
                for conn in sorted(reader.connections, key=lambda c: c.topic):
                    print(f'  Topic: {conn.topic} | Type: {conn.msgtype} | '
                          f'Count: {conn.msgcount}')
        except Exception as exc:     # a split cut short, a foreign file
            raise SystemExit(f'ros2 bag info: {one}: not readable ({exc})') from None
    return 0


def launch(argv) -> int:
    print('ros2 launch: the launch package has no PyPI wheel, so this pip set-up cannot run '
          'launch files. `make demo` starts the simulator, trainer and agent of '
          'train.launch.py (rl_nav_tools/launcher.py); or start each with `ros2 run <package> '
          '<executable>` (docs/LEARNING.md). A real ROS 2 install runs launch files as they '
          'are.', file=sys.stderr)
    return 2


VERBS = {'run': run, 'topic': topic, 'bag': bag, 'launch': launch}


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if not argv or argv[0] not in VERBS:
        print(f"usage: ros2 {{{','.join(VERBS)}}} ... (rl_nav's pip set-up; "
              'scripts/ros2_shim.py)', file=sys.stderr)
        return 2
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    return VERBS[argv[0]](argv[1:])


if __name__ == '__main__':
    sys.exit(main())
