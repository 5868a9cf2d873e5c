#!/usr/bin/env python3
"""A trained policy with the safety shield at several radii, in the core (no ROS).

Evaluates a policy file (policies/*.npz, or export_policy's output) deterministically on
the first --episodes held-out seeds of each world with the shield off (0) and at each
--radii value (core/shield.py, the agent's shield_radius), and prints one JSON line each:
what the shield turns collisions into when only deployment uses it.

    python benchmarks/shield_eval.py --policy policies/sac_random_obstacles.npz \\
        --radii 0,0.182,0.186,0.19,0.2,0.22
"""

import argparse
import json
import pathlib
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
for package in ('rl_nav_tools', 'rl_nav_agent', 'rl_nav_sim', 'rl_nav_common'):
    sys.path.insert(0, str(ROOT / 'src' / package))

from rl_nav_agent.core.observation import ObservationConfig  # noqa: E402
from rl_nav_agent.core.policy import Policy  # noqa: E402
from rl_nav_agent.core.policy_file import load_policy  # noqa: E402
from rl_nav_agent.core.task import TaskConfig  # noqa: E402
from rl_nav_tools.learning.core_training import evaluate  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--policy', default=str(ROOT / 'policies' / 'sac_random_obstacles.npz'))
    ap.add_argument('--episodes', type=int, default=100)
    ap.add_argument('--radii', default='0,0.19,0.2', help='shield radii, m (0 = off)')
    ap.add_argument('--worlds', default='random_obstacles')
    args = ap.parse_args()
    obs_cfg = ObservationConfig()
    policy = Policy(obs_cfg.dim, 2)
    policy.load(load_policy(args.policy)[0])
    for world in args.worlds.split(','):
        for radius in (float(r) for r in args.radii.split(',')):
            t0 = time.monotonic()
            result = evaluate(policy, args.episodes, obs_cfg, world,
                              TaskConfig(shield_radius=radius))
            print(json.dumps({'world': world, 'shield_radius': radius, **result,
                              'episodes': args.episodes,
                              'seconds': round(time.monotonic() - t0, 1)}), flush=True)


if __name__ == '__main__':
    main()
