#!/usr/bin/env python3
"""What a policy's failed held-out episodes look like, in the core (no ROS).

Evaluates a policy file deterministically on the first --episodes held-out seeds and, for
each episode it does not finish at the goal, prints its outcome and its last --last steps:
the nearest lidar sector (m, and its bearing), the goal's distance and bearing, and the
command (v m/s, w rad/s). One line per step; a summary line at the end.

    python benchmarks/failures.py --policy policies/sac_random_obstacles.npz --last 8
    python benchmarks/failures.py --policy runs/demo/checkpoint.pt --render /tmp/failures

--policy takes a policy file or a trainer checkpoint; --render DIR also draws each failed
episode (world, path, goal) to DIR/<seed>.png.
"""

import argparse
import math
import pathlib
import sys

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
for package in ('rl_nav_tools', 'rl_nav_agent', 'rl_nav_sim', 'rl_nav_common'):
    sys.path.insert(0, str(ROOT / 'src' / package))

from rl_nav_agent.core import outcomes  # noqa: E402
from rl_nav_agent.core.observation import ObservationConfig  # noqa: E402
from rl_nav_agent.core.task import TaskConfig, action_to_command  # noqa: E402
from rl_nav_common.episodes import eval_seeds  # noqa: E402
from rl_nav_tools.run.evaluate import policy_from_checkpoint  # noqa: E402
from rl_nav_tools.learning.nav_task import NavTask  # noqa: E402
from rl_nav_tools.run.rendering import render_record  # noqa: E402

NAMES = {outcomes.GOAL: 'goal', outcomes.COLLISION: 'collision', outcomes.TIMEOUT: 'timeout'}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--policy', default=str(ROOT / 'policies' / 'sac_random_obstacles.npz'))
    ap.add_argument('--episodes', type=int, default=100)
    ap.add_argument('--last', type=int, default=8, help='steps shown before each failure')
    ap.add_argument('--world', default='random_obstacles')
    ap.add_argument('--render', default='', help='a folder for a picture of each failure')
    args = ap.parse_args()
    obs_cfg, task_cfg = ObservationConfig(), TaskConfig()
    policy = policy_from_checkpoint(args.policy, obs_cfg.dim)
    env = NavTask(args.world, seed=12345, obs_cfg=obs_cfg, task_cfg=task_cfg)
    width = obs_cfg.fov / obs_cfg.sectors
    counts = dict.fromkeys(NAMES.values(), 0)
    for seed in eval_seeds(args.episodes):
        obs, done, steps = env.reset(seed), False, []
        while not done:
            action = policy.act(obs, deterministic=True)[0]
            steps.append((obs, action))
            obs, _, term, trunc, outcome = env.step(action)
            done = term or trunc
        counts[NAMES[outcome]] += 1
        if outcome == outcomes.GOAL:
            continue
        print(f'seed {seed}: {NAMES[outcome]} after {len(steps)} steps')
        if args.render:
            pathlib.Path(args.render).mkdir(parents=True, exist_ok=True)
            render_record(args.world, seed, env.poses, env.episodes[0].goal,
                          pathlib.Path(args.render) / f'{seed}.png')
        for o, a in steps[-args.last:]:
            sectors = o[:obs_cfg.sectors] * obs_cfg.max_range
            i = int(np.argmin(sectors))
            bearing = math.degrees(-obs_cfg.fov / 2 + (i + 0.5) * width)
            goal = math.degrees(math.atan2(o[obs_cfg.sectors + 2], o[obs_cfg.sectors + 1]))
            v, w = action_to_command(task_cfg, a)
            print(f'  nearest {sectors[i]:.2f} m at {bearing:+4.0f} deg | goal '
                  f'{o[obs_cfg.sectors] * obs_cfg.max_goal_distance:.2f} m at {goal:+4.0f} '
                  f'deg | v {v:.2f} m/s, w {w:+.2f} rad/s')
    print(f'{args.episodes} episodes: ' + ', '.join(f'{k} {n}' for k, n in counts.items()))


if __name__ == '__main__':
    main()
