#!/usr/bin/env python3
"""How much motion the agent's motion inputs read where nothing moves: the expert's
episodes in each world family (rl_nav_tools/learning/demonstrations.py, noise 0.1), with
the closing and lateral speeds in the observation (motion_scale 0.5, core/motion.py); for
each family the share of sector readings above a threshold (0.2 of the scale, 0.1 m/s).
Families with movers (crowd, moving_obstacles, warehouse) read what moves, the others
should read nearly nothing. One JSON line a family.

    python benchmarks/motion_in_still_worlds.py --episodes 20
"""

import argparse
import json

import numpy as np

from rl_nav_agent.core.observation import ObservationConfig
from rl_nav_tools.learning.demonstrations import expert_transitions

FAMILIES = 'maze,office,random_obstacles,forest,warehouse,crowd'


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--episodes', type=int, default=20)
    ap.add_argument('--seed', type=int, default=5000)
    ap.add_argument('--worlds', default=FAMILIES)
    ap.add_argument('--threshold', type=float, default=0.2, help='of the scale (0.5 m/s)')
    args = ap.parse_args()
    cfg = ObservationConfig(motion_scale=0.5)
    n = cfg.sectors
    closing = slice(n + 5, 2 * n + 5)
    lateral = slice(2 * n + 5, 3 * n + 5)
    for world in args.worlds.split(','):
        rows = np.array([rec.observation for rec in expert_transitions(
            args.episodes, args.seed, 0.1, world, obs_cfg=cfg)], np.float64)
        print(json.dumps({
            'world': world, 'observations': len(rows),
            'lateral_over': round(float(np.mean(np.abs(rows[:, lateral]) > args.threshold)), 4),
            'closing_over': round(float(np.mean(np.abs(rows[:, closing]) > args.threshold)), 4),
            'lateral_p99': round(float(np.quantile(np.abs(rows[:, lateral]), 0.99)), 3)}),
            flush=True)


if __name__ == '__main__':
    main()
