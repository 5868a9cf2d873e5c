#!/usr/bin/env python3
"""Which held-out seeds the policies of several runs fail: each run's eval.json (make demo's
evaluation in its simulator) read, and every seed that failed at least once counted.

    python benchmarks/hard_seeds.py runs/gate_s0 runs/main_s1 runs/main_s2
    python benchmarks/hard_seeds.py --min 5 --geometry runs/*/

--geometry also measures each held-out episode on the world's map (the expert's path,
rl_nav_sim.environment.planning.CostToGo): the narrowest clearance along the path (the
distance from the path to the nearest obstacle, m; the robot's radius is 0.18 m) and the
path's length over the straight start-goal distance, and compares the seeds failed by at
least --min runs with those no run failed.
"""

import argparse
import collections
import json
import math
import pathlib
import statistics
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1]
for package in ('rl_nav_tools', 'rl_nav_agent', 'rl_nav_sim', 'rl_nav_common'):
    sys.path.insert(0, str(ROOT / 'src' / package))


def path_geometry(seeds) -> dict:
    """seed -> (narrowest clearance along the expert's path, m; path length / straight
    distance)."""
    from rl_nav_tools.learning.expert import Expert
    from rl_nav_tools.learning.nav_task import NavTask
    env, expert, out = NavTask(seed=0), Expert(), {}
    for seed in seeds:
        env.reset(seed)
        start, goal = env.poses[-1][:2], env.sim.goals[0]
        expert.plan(env.sim.arenas[0].world, goal, env.sim.robot_cfg.radius)
        field = expert.field
        path = field.descend(start, 100_000)
        length = sum(math.dist(a, b) for a, b in zip(path, path[1:]))
        out[seed] = (min(float(field.clearance[field.cell(p)]) for p in path),
                     length / max(math.dist(start, goal), 1e-6))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('runs', nargs='+', help='run folders with an eval.json')
    ap.add_argument('--min', type=int, default=1, help='list seeds failed by at least this '
                    'many runs')
    ap.add_argument('--geometry', action='store_true', help="measure each episode's path "
                    'on the map (narrowest clearance, detour) and compare')
    args = ap.parse_args()
    failed, runs = collections.Counter(), []
    for run in args.runs:
        path = pathlib.Path(run) / 'eval.json'
        if not path.exists():
            continue
        result = json.loads(path.read_text())
        misses = {s: o for s, o in zip(result['seeds'], result['outcomes']) if o != 'goal'}
        failed.update(misses.keys())
        runs.append(run)
        print(f"{run}: success {result['success_rate']:.2f}, collision "
              f"{result['collision_rate']:.2f}, {len(misses)} failed")
    if not runs:
        raise SystemExit('no eval.json in the folders given')
    print(f'{len(runs)} runs; {len(failed)} seeds failed at least once')
    for k in (2, 3, 5, len(runs)):
        print(f'  failed in at least {k} runs: {sum(n >= k for n in failed.values())}')
    geometry = path_geometry(sorted(set(result['seeds']))) if args.geometry else {}
    for seed, n in failed.most_common():
        if n >= args.min:
            extra = ''
            if seed in geometry:
                extra = (f': narrowest clearance {geometry[seed][0]:.3f} m, path '
                         f'{geometry[seed][1]:.2f} x the straight line')
            print(f'  seed {seed}: failed in {n} of {len(runs)}{extra}')
    if geometry:
        groups = {f'failed in >= {args.min} runs': [s for s in geometry
                                                    if failed[s] >= args.min],
                  'never failed': [s for s in geometry if failed[s] == 0]}
        for name, seeds in groups.items():
            if seeds:
                print(f'{name} ({len(seeds)} seeds): narrowest clearance mean '
                      f'{statistics.mean(geometry[s][0] for s in seeds):.3f} m, path '
                      f'{statistics.mean(geometry[s][1] for s in seeds):.2f} x the straight '
                      'line')


if __name__ == '__main__':
    main()
