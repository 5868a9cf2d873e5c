#!/usr/bin/env python3
"""What a policy's timeouts are, in a family of corridors (issue #30: mazes and offices fall
short by timeouts): each held-out episode runs for --max-steps instead of the task's 400,
and the map's path distance to the goal (core/plan.py's path_field, for this measurement
only: the policy stays mapless) is read at the start, at its best and at the end.

    python benchmarks/maze_traps.py runs/demo --world maze --episodes 100 --max-steps 1200
    python benchmarks/maze_traps.py policy.npz --world office
    python benchmarks/maze_traps.py --expert --world maze   # the map-aware expert instead

Prints one line per episode that did not reach its goal within the task's steps, then a
JSON line: goals within the task's steps and within --max-steps, collisions, the episodes
**trapped** (timed out, never --gain m of path nearer than where they started), the steps to
the goals (median, 95th percentile), the mean speed over the ground and the share of steps
slower than SLOW (turning on the spot, hesitating).
"""

import argparse
import dataclasses
import json
import pathlib
import sys

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
for package in ('rl_nav_tools', 'rl_nav_agent', 'rl_nav_sim', 'rl_nav_common'):
    sys.path.insert(0, str(ROOT / 'src' / package))

from rl_nav_agent.core import outcomes  # noqa: E402
from rl_nav_agent.core.observation import ObservationConfig  # noqa: E402
from rl_nav_agent.core.plan import path_field  # noqa: E402
from rl_nav_agent.core.task import TaskConfig  # noqa: E402
from rl_nav_common.episodes import eval_seeds  # noqa: E402
from rl_nav_sim.environment.occupancy import occupancy_grid  # noqa: E402
from rl_nav_tools.learning.expert import Expert  # noqa: E402
from rl_nav_tools.learning.nav_task import MAP_RESOLUTION, NavTask  # noqa: E402
from rl_nav_tools.run.robustness import load_run  # noqa: E402


SLOW = 0.2         # m/s


def episode(env: NavTask, policy, seed: int) -> dict:
    """One held-out episode to its end: its outcome, steps, path distances and speeds.
    policy: a Policy, or an Expert (it plans on the map)."""
    obs = env.reset(seed)
    cells, origin = occupancy_grid(env.sim.world_of(0), MAP_RESOLUTION)
    field = path_field(cells, origin, MAP_RESOLUTION, env.episodes[0].goal)
    expert = isinstance(policy, Expert)
    if expert:
        policy.plan(env.sim.arenas[0].world, env.sim.goals[0], env.sim.robot_cfg.radius)
    start = best = field.path_distance(env.poses[-1][:2])
    done = False
    while not done:
        action = (policy.act(env.poses[-1]).astype(np.float32) if expert
                  else policy.act(obs, deterministic=True)[0])
        obs, _, term, trunc, outcome = env.step(action)
        done = term or trunc
        best = min(best, field.path_distance(env.poses[-1][:2]))
    xy = np.asarray(env.poses)[:, :2]
    speed = np.hypot(*np.diff(xy, axis=0).T) / env.sim.config.control_period
    return {'seed': seed, 'outcome': outcomes.name(outcome), 'steps': len(speed),
            'start_m': round(start, 2), 'best_m': round(best, 2),
            'end_m': round(field.path_distance(env.poses[-1][:2]), 2),
            'speed': round(float(speed.mean()), 3),
            'slow': round(float(np.mean(speed < SLOW)), 3)}


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('run', nargs='?', help='a run folder (checkpoint.pt) or a policy file '
                    '(.npz)')
    ap.add_argument('--expert', action='store_true',
                    help="the map-aware expert drives instead (the demonstrations' own)")
    ap.add_argument('--world', default='maze')
    ap.add_argument('--episodes', type=int, default=100)
    ap.add_argument('--max-steps', type=int, default=1200)
    ap.add_argument('--gain', type=float, default=1.0,
                    help='m of path nearer than the start that an untrapped episode reached')
    args = ap.parse_args(argv)
    if args.expert == bool(args.run):
        ap.error('give a run or policy file, or --expert')
    if args.expert:
        obs_cfg, task_cfg = ObservationConfig(), TaskConfig()
        policy = Expert(task_cfg)
    else:
        policy, obs_cfg, task_cfg = load_run(args.run)
    limit = task_cfg.max_steps
    env = NavTask(args.world, seed=12345, obs_cfg=obs_cfg,
                  task_cfg=dataclasses.replace(task_cfg, max_steps=args.max_steps))
    rows = [episode(env, policy, s) for s in eval_seeds(args.episodes)]
    for r in rows:
        if r['outcome'] != 'goal' or r['steps'] > limit:
            print(json.dumps(r))
    goal = [r for r in rows if r['outcome'] == 'goal']
    steps = np.array([r['steps'] for r in goal]) if goal else np.zeros(1)
    summary = {
        'run': 'expert' if args.expert else args.run, 'world': args.world,
        'episodes': len(rows),
        f'goals_within_{limit}': sum(r['steps'] <= limit for r in goal),
        f'goals_within_{args.max_steps}': len(goal),
        'collisions': sum(r['outcome'] == 'collision' for r in rows),
        'trapped': sum(r['outcome'] == 'timeout' and r['best_m'] > r['start_m'] - args.gain
                       for r in rows),
        'goal_steps_median': float(np.median(steps)),
        'goal_steps_p95': round(float(np.percentile(steps, 95)), 1),
        'speed': round(float(np.mean([r['speed'] for r in rows])), 3),
        'slow_share': round(float(np.mean([r['slow'] for r in rows])), 3)}
    print(json.dumps(summary))
    return summary


if __name__ == '__main__':
    main()
