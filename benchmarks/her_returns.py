#!/usr/bin/env python3
"""HER on the dense navigation reward, against the returns it learns with: cells of the
`standard` study (learning/study/runs.py's run: make demo's configuration in the core, 200
demonstrations, half of each minibatch from them, [128, 128]; no tuned parameters) with
and without HER, at n-step returns of 1 and 5. With HER the agent's own transitions are
n-step and their relabelled copies one-step (core/her.py).

Prints, per cell, held-out success / collision in % on 100 seeds at each evaluation (the
last is the final policy) and the cell's wall time (cells run --workers at a time); with
--actions also the deterministic policy's mean action (linear, angular, in [-1, 1]) over
the first 30 steps of 3 held-out episodes at each evaluation (a saturated actor shows as
+-1.00 on both). --params: a tuned file `make study` wrote (runs/study_standard/tuned/
<algorithm>.yaml) instead of the untuned base.

    python benchmarks/her_returns.py                                  # docs/EXPERIMENTS.md
    python benchmarks/her_returns.py --algorithms td3 --her yes --n-step 1,5 --seeds 1
    python benchmarks/her_returns.py --algorithms ddpg --her yes --n-step 3 --seeds 0 \
        --steps 10000 --evals 4 --actions --params runs/study_standard/tuned/ddpg.yaml
"""

from __future__ import annotations

import argparse
import concurrent.futures
import itertools
import multiprocessing
import time

import numpy as np
import yaml

from rl_nav_tools.learning.study.cli import PRESETS
from rl_nav_tools.learning.study.runs import Variant, agent_params, run


def mean_action(learner, policy) -> dict:
    """The deterministic policy's mean action over the first 30 steps of 3 held-out
    episodes, in the cells' own observation and reward (a probe for core_training.train)."""
    from rl_nav_agent.nodes.agent_params import observation_config, task_config
    from rl_nav_common.episodes import eval_seeds
    from rl_nav_tools.learning.nav_task import NavTask
    agent = agent_params(Variant(learner.cfg.algorithm))     # dense, as every cell here
    env = NavTask(obs_cfg=observation_config(agent), task_cfg=task_config(agent))
    actions = []
    for seed in eval_seeds(3):
        obs = env.reset(seed=seed)
        for _ in range(30):
            actions.append(policy.act(obs, deterministic=True)[0])
            obs, _, terminated, truncated, _ = env.step(actions[-1])
            if terminated or truncated:
                break
    return {'mean_action': [round(float(v), 2) for v in np.mean(actions, axis=0)]}


def cell(job) -> tuple:
    algorithm, her, n_step, seed, steps, evals, episodes, params, actions = job
    preset = PRESETS['standard']
    t0 = time.monotonic()
    curve = run(Variant(algorithm, her), seed, steps, max(steps // evals, 1), episodes,
                {**preset['base'], **params, 'n_step': n_step},
                demonstrations=preset['demonstrations'],
                probe=mean_action if actions else None)
    return job, curve, time.monotonic() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--algorithms', default='td3,sac')
    ap.add_argument('--her', default='yes,no', help='yes, no or both (yes,no)')
    ap.add_argument('--n-step', default='1,5')
    ap.add_argument('--seeds', default='0,1')
    ap.add_argument('--steps', type=int, default=20_000)
    ap.add_argument('--evals', type=int, default=2)
    ap.add_argument('--episodes', type=int, default=100, help='held-out seeds per evaluation')
    ap.add_argument('--workers', type=int, default=2)
    ap.add_argument('--actions', action='store_true',
                    help="print the policy's mean action at each evaluation")
    ap.add_argument('--params', default='', help='a tuned parameters file of make study')
    args = ap.parse_args()
    params = {}
    if args.params:
        with open(args.params) as f:
            params = yaml.safe_load(f)['/**']['ros__parameters']
        params.pop('algorithm', None)
    hers = [{'yes': True, 'no': False}[h] for h in args.her.split(',')]
    jobs = [(a, h, int(n), int(s), args.steps, args.evals, args.episodes, params,
             args.actions)
            for s, a, h, n in itertools.product(args.seeds.split(','),
                                                args.algorithms.split(','), hers,
                                                args.n_step.split(','))]
    print('| algorithm | HER | n-step | seed | success / collision % per evaluation | '
          'wall s |\n| --- | --- | --- | --- | --- | --- |', flush=True)
    with concurrent.futures.ProcessPoolExecutor(     # fresh interpreters: no torch state
            args.workers, mp_context=multiprocessing.get_context('spawn')) as pool:
        for (algorithm, her, n_step, seed, *_), curve, took in pool.map(cell, jobs):
            points = ', '.join(f"{p['steps']}: {p['success']:.0%} / {p['collision']:.0%}"
                               + (f" (action {p['mean_action']})" if 'mean_action' in p
                                  else '') for p in curve)
            print(f"| {algorithm} | {'yes' if her else 'no'} | {n_step} | {seed} | {points} | "
                  f'{took:.0f} |', flush=True)


if __name__ == '__main__':
    main()
