#!/usr/bin/env python3
"""Success with and without a global plan in large worlds (#33's point 2).

For each world, the policy (deterministic, unchanged) drives the first --episodes held-out
seeds twice in the simulator core (rl_nav_tools/learning/nav_task.py): steering for the
goal alone, and steering along a plan (core/plan.py's steering_point, --lookahead m) that
core/plan.py's GridPlanner makes on the world's map (sim_node's map message, 5 cm; with
--source scans on the grid the robot's own scans make, core/scan_map.py) and remakes every
1 s, as planner_node and agent_node do over topics. Episodes get --max-steps (the paths are
long). Prints one JSON line per (world, lookahead) and a markdown table.

    python benchmarks/plan_following.py                       # the shipped policy
    python benchmarks/plan_following.py runs/demo --worlds maze_large --episodes 20
"""

import argparse
import dataclasses
import json
import pathlib
import sys

import torch

ROOT = pathlib.Path(__file__).resolve().parents[1]
for package in ('rl_nav_tools', 'rl_nav_agent', 'rl_nav_sim', 'rl_nav_common'):
    sys.path.insert(0, str(ROOT / 'src' / package))

from rl_nav_tools.learning.core_training import evaluate  # noqa: E402
from rl_nav_tools.run.robustness import load_run  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('run', nargs='?', default=str(ROOT / 'policies/sac_random_obstacles.npz'),
                    help='a policy file (.npz) or a run folder with a checkpoint.pt')
    ap.add_argument('--worlds', default='maze_large,office_large')
    ap.add_argument('--episodes', type=int, default=100)
    ap.add_argument('--lookahead', type=float, default=1.5, help='m along the plan')
    ap.add_argument('--max-steps', type=int, default=1500, help='steps before a timeout')
    ap.add_argument('--source', choices=('map', 'scans'), default='map',
                    help="what plans are made on (planner_node's map_source)")
    args = ap.parse_args()
    torch.set_num_threads(1)
    policy, obs_cfg, task_cfg = load_run(args.run)
    task_cfg = dataclasses.replace(task_cfg, max_steps=args.max_steps)
    rows = []
    for world in args.worlds.split(','):
        for lookahead in (0.0, args.lookahead):
            result = evaluate(policy, args.episodes, obs_cfg, world=world, task_cfg=task_cfg,
                              plan_lookahead=lookahead, plan_source=args.source)
            result['timeout'] = round(1.0 - result['success'] - result['collision'], 4)
            row = {'run': args.run, 'world': world, 'plan_lookahead': lookahead,
                   'plan_source': args.source,
                   'episodes': args.episodes, 'max_steps': args.max_steps, **result}
            print(json.dumps(row), flush=True)
            rows.append(row)
    print('\n| world | plan | success | collision | timeout |')
    print('| --- | --- | --- | --- | --- |')
    for r in rows:
        plan = (f"on the {r['plan_source']}, lookahead {r['plan_lookahead']} m"
                if r['plan_lookahead'] else 'none')
        print(f"| {r['world']} | {plan} | {r['success']:.0%} | {r['collision']:.0%} | "
              f"{r['timeout']:.0%} |")
    return 0


if __name__ == '__main__':
    sys.exit(main())
