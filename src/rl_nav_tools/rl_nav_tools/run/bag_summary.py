"""bag_summary: what a recording holds, episode by episode, and trajectory PNGs.

    bag_summary runs/demo/eval_bag [--render runs/demo/episodes --world random_obstacles]

Episodes end at each rl_nav_msgs/EpisodeResult; a robot's trajectory is its odometry
between the end of its previous episode and this one.
"""

from __future__ import annotations

import argparse
import collections
import json
import pathlib
import sys

import numpy as np

from rl_nav_common.stamps import stamp_ns
from rl_nav_agent.bags.replay import iter_messages
from rl_nav_agent.core import outcomes
from rl_nav_agent.core.observation import yaw_from_quaternion
from rl_nav_tools.run.rendering import render_record


def robot_of(topic: str) -> str:
    parts = topic.strip('/').split('/')
    return parts[-2] if len(parts) >= 2 else '/'


def _stamp(msg) -> int:
    return stamp_ns(msg.header.stamp)


def read_episodes(recording) -> list[dict]:
    """Episodes in the order they ended. A robot's odometry is cut at each episode's end:
    the terminal observation carries the EpisodeResult's stamp, and the reset's first
    observation (same stamp, published after it) opens the next episode."""
    poses = collections.defaultdict(list)        # robot -> [(stamp, x, y, yaw)]
    goals = collections.defaultdict(list)        # robot -> [(stamp, goal)]
    results = []
    for topic, msgtype, _, msg in iter_messages([recording], {
            'nav_msgs/msg/Odometry', 'rl_nav_msgs/msg/EpisodeResult',
            'geometry_msgs/msg/PoseStamped'}):
        if msgtype == 'nav_msgs/msg/Odometry':
            q = msg.pose.pose.orientation
            poses[robot_of(topic)].append((_stamp(msg), msg.pose.pose.position.x,
                                           msg.pose.pose.position.y,
                                           yaw_from_quaternion(q.x, q.y, q.z, q.w)))
        elif msgtype == 'geometry_msgs/msg/PoseStamped':
            goals[robot_of(topic)].append((_stamp(msg), (msg.pose.position.x,
                                                         msg.pose.position.y)))
        else:
            results.append(msg)
    cursor = collections.defaultdict(int)
    episodes = []
    for msg in results:
        robot = msg.robot_id.strip('/').split('/')[-1] or '/'
        track, i, end = poses.get(robot, []), cursor[robot], _stamp(msg)
        j = next((k for k in range(i, len(track)) if track[k][0] >= end), len(track) - 1)
        trajectory = [p[1:] for p in track[i:j + 1]]
        cursor[robot] = j + 1
        start = track[i][0] if i < len(track) else end
        goal = next((g for t, g in reversed(goals.get(robot, [])) if t <= start),
                    goals[robot][0][1] if goals.get(robot) else None)
        episodes.append({
            'robot': robot, 'episode_id': int(msg.episode_id),
            'outcome': outcomes.name(msg.outcome),
            'steps': int(msg.steps), 'return': float(msg.episode_return),
            'path_length_m': float(msg.path_length),
            'sim_duration_s': msg.sim_duration.sec + msg.sim_duration.nanosec * 1e-9,
            'seed': int(msg.world_seed), 'goal': goal, 'trajectory': trajectory})
    return episodes


def summary(episodes) -> dict:
    counts = collections.Counter(e['outcome'] for e in episodes)
    return {'episodes': len(episodes), 'outcomes': dict(counts),
            'mean_steps': float(np.mean([e['steps'] for e in episodes])) if episodes else 0,
            'sim_duration_s': float(sum(e['sim_duration_s'] for e in episodes))}


def unrenderable(e: dict) -> str:
    """Why an episode cannot be drawn ('' if it can)."""
    if e['goal'] is None:
        return 'no goal recorded'
    if len(e['trajectory']) < 2:
        return f"{len(e['trajectory'])} pose(s) recorded"
    return ''


def render(episodes, out_dir, world: str) -> tuple[list[pathlib.Path], list[tuple[int, str]]]:
    """One PNG per episode that can be drawn; (paths, [(index, why) of those skipped])."""
    out_dir = pathlib.Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths, skipped = [], []
    for k, e in enumerate(episodes):
        why = unrenderable(e)
        if why:
            skipped.append((k, why))
            continue
        path = out_dir / f"episode_{k:03d}_{e['outcome']}.png"
        paths.append(render_record(world, e['seed'], e['trajectory'], e['goal'], path))
    return paths, skipped


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('recording', help='a bag, or a folder of split bags')
    ap.add_argument('--render', help='write one PNG per episode into this folder')
    ap.add_argument('--world', default='random_obstacles', help='world the bag was recorded '
                    'in (for --render)')
    ap.add_argument('--json', action='store_true', help='print the summary as JSON')
    args = ap.parse_args(sys.argv[1:] if argv is None else argv)
    if not pathlib.Path(args.recording).exists():
        print(f'bag_summary: {args.recording} does not exist', file=sys.stderr)
        return 2
    episodes = read_episodes(args.recording)
    s = summary(episodes)
    if args.json:
        print(json.dumps(s))
    else:
        print(f"{s['episodes']} episodes, {s['sim_duration_s']:.1f} s of sim time, "
              f"outcomes {s['outcomes']}, mean {s['mean_steps']:.1f} steps")
        for k, e in enumerate(episodes):
            print(f"  {k:3d}  {e['robot']:>8}  episode {e['episode_id']:4d}  "
                  f"{e['outcome']:9}  {e['steps']:4d} steps  return {e['return']:7.2f}  "
                  f"path {e['path_length_m']:5.2f} m  seed {e['seed']}")
    if args.render:
        paths, skipped = render(episodes, args.render, args.world)
        print(f'{len(paths)} trajectory PNG(s) in {args.render}')
        if skipped:
            shown = ', '.join(f'{k} ({why})' for k, why in skipped[:10])
            more = f' and {len(skipped) - 10} more' if len(skipped) > 10 else ''
            print(f'skipped {len(skipped)} episode(s) that cannot be drawn: {shown}{more} '
                  '(episodes cut at the start or end of a recording)')
    return 0


if __name__ == '__main__':
    sys.exit(main())
