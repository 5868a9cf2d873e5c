#!/usr/bin/env python3
"""Success of trained policies in world families they were not trained on.

Loads each run's checkpoint.pt (the published policy, as `evaluate` does) and evaluates
it, deterministic and unchanged, on the first --episodes held-out seeds of each world in
the simulator core (rl_nav_tools/learning/nav_task.py: sim_node's physics and lidar, the agent's
observation and episode code). Prints one JSON line per (run, world), a markdown table,
and a table of the collisions by kind (still obstacle, moving obstacle, struck from
behind, struck while stopped). --evasion-horizons evaluates each run at each of these
agent `evasion_horizon` values (core/evasion.py; a row per run and value) instead of the
run's own. --plan scans steers each policy along plans made on nothing but its own scans
(core/scan_map.py, as planner_node's map_source scans; --plan map: on the world's map),
--plan-lookahead m along them (the agent's plan_lookahead), --rotate-to-plan turning in
place towards them beyond that angle (the agent's rotate_to_plan, core/rotation_shim.py).

    python benchmarks/unseen_worlds.py runs/d200s0 runs/d200s1 runs/d200s2
    python benchmarks/unseen_worlds.py policies/sac_random_obstacles.npz   # a policy file
    python benchmarks/unseen_worlds.py runs/mixed_lat_s0 --evasion-horizons 0,2.5
    python benchmarks/unseen_worlds.py runs/mixed_s0 --evasion-horizons 2.5 --plan scans
    python benchmarks/unseen_worlds.py runs/mixed_s0 --evasion-horizons 2.5 --plan scans \
        --rotate-to-plan 1.57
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

from rl_nav_tools.learning.collisions import KINDS  # noqa: E402
from rl_nav_tools.learning.core_training import evaluate  # noqa: E402
from rl_nav_tools.run.robustness import load_run  # noqa: E402
from rl_nav_sim.environment.world import FAMILIES  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('runs', nargs='+', help='run folders with a checkpoint.pt, or policy files '
                    '(.npz, with the observation layout they carry)')
    ap.add_argument('--worlds', default=','.join(FAMILIES))
    ap.add_argument('--episodes', type=int, default=100)
    ap.add_argument('--evasion-horizons', default='',
                    help="comma-separated evasion_horizon values, s (0 = off; '' = the run's)")
    ap.add_argument('--plan', choices=('none', 'scans', 'map'), default='none',
                    help='steer along plans made on the robot\'s own scans or on the map')
    ap.add_argument('--plan-lookahead', type=float, default=1.5,
                    help='m along the plan (agent plan_lookahead)')
    ap.add_argument('--rotate-to-plan', type=float, default=None,
                    help="rad: turn in place towards a plan's steering point beyond it "
                    "(agent rotate_to_plan; default the run's)")
    args = ap.parse_args()
    plan = {} if args.plan == 'none' else {'plan_lookahead': args.plan_lookahead,
                                           'plan_source': args.plan}
    horizons = [float(h) for h in args.evasion_horizons.split(',') if h.strip()]
    torch.set_num_threads(1)
    worlds = args.worlds.split(',')
    rows = {}
    for path in args.runs:
        policy, obs_cfg, run_task = load_run(path)
        for h in horizons or [None]:
            task_cfg = run_task if h is None else dataclasses.replace(run_task,
                                                                      evasion_horizon=h)
            run = path if h is None else f'{path} (evasion {h:g} s)'
            if plan:
                run += f' (plans on {args.plan}, {args.plan_lookahead:g} m)'
            if args.rotate_to_plan is not None:
                task_cfg = dataclasses.replace(task_cfg, rotate_to_plan=args.rotate_to_plan)
                run += f' (turning to the plan beyond {args.rotate_to_plan:g} rad)'
            for world in worlds:
                result = evaluate(policy, args.episodes, obs_cfg, world=world,
                                  task_cfg=task_cfg, **plan)
                print(json.dumps({'run': run, 'world': world, 'episodes': args.episodes,
                                  'evasion_horizon': task_cfg.evasion_horizon,
                                  'rotate_to_plan': task_cfg.rotate_to_plan,
                                  'plan': args.plan, **result}),
                      flush=True)
                rows.setdefault(run, {})[world] = result
    print('\n| run | ' + ' | '.join(worlds) + ' |')
    print('| --- |' + ' --- |' * len(worlds))
    for run, results in rows.items():
        print(f'| {run} | ' + ' | '.join(
            f"{results[w]['success']:.0%} / {results[w]['collision']:.0%}" for w in worlds)
            + ' |')
    print('\ncollisions by kind (rl_nav_tools/learning/collisions.py), episodes:')
    print('\n| run | world | ' + ' | '.join(KINDS) + ' |')
    print('| --- | --- |' + ' --- |' * len(KINDS))
    for run, results in rows.items():
        for w in worlds:
            kinds = results[w]['collision_kinds']
            print(f'| {run} | {w} | ' + ' | '.join(str(kinds[k]) for k in KINDS) + ' |')
    return 0


if __name__ == '__main__':
    sys.exit(main())
