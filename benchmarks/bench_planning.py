#!/usr/bin/env python3
"""The cost of the map-aware planner (rl_nav_sim.environment.planning.CostToGo): what the
expert pays at the start of every demonstration episode and the solvability tests for every
seed they check. Prints one JSON line: milliseconds per plan in each family, over the
episodes of its first --seeds seeds (most of it is the grid's clearance, the nearest static
obstacle to every 0.1 m cell; then the cost to go over the grid).

    python benchmarks/bench_planning.py --seeds 20
"""

import argparse
import json
import time

import numpy as np

from rl_nav_sim.environment.planning import CostToGo
from rl_nav_sim.environment.sampling import sample_start_goal
from rl_nav_sim.environment.world import resolve_world

FAMILIES = ('random_obstacles', 'maze', 'moving_obstacles', 'warehouse', 'office', 'forest',
            'crowd')


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--seeds', type=int, default=20)
    ap.add_argument('--families', default=','.join(FAMILIES))
    args = ap.parse_args()
    out = {}
    for family in args.families.split(','):
        episodes = []
        for seed in range(args.seeds):
            world = resolve_world(family, seed)
            sg = sample_start_goal(world, np.random.default_rng([seed, 0]), 0.35, 2.0)
            episodes.append((world, sg.goal))
        t0 = time.perf_counter()
        for world, goal in episodes:
            CostToGo(world, goal, 0.18)
        out[family] = round((time.perf_counter() - t0) / args.seeds * 1e3, 2)
    print(json.dumps({'seeds': args.seeds, 'ms_per_plan': out}))


if __name__ == '__main__':
    main()
