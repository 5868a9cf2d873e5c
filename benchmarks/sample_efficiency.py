#!/usr/bin/env python3
"""Sample efficiency of an off-policy configuration on the navigation task, in one process.

Trains with rl_nav's learner (the trainer's own code) on benchmarks/nav_task.py (the
agent's observation, reward and episode code over the simulator core) for --steps
environment steps at a fixed update-to-data ratio, evaluating the deterministic policy on
the first --eval-episodes held-out seeds every --eval-every steps. Prints one JSON line per
evaluation and a final one; wall time is reported but is not the point (use make demo for
wall-clock figures, and run one timed thing at a time).

    python benchmarks/sample_efficiency.py --steps 60000 --n-step 3 --seed 0
"""

import argparse
import json
import time

import numpy as np
import torch

from nav_task import NavTask

from rl_nav_agent.core import outcomes
from rl_nav_agent.core.policy import Policy
from rl_nav_agent.training.learner import LearnerConfig, make_learner
from rl_nav_common.episodes import eval_seeds


def evaluate(policy: Policy, episodes: int) -> dict:
    env = NavTask(seed=12345)
    counts = {outcomes.GOAL: 0, outcomes.COLLISION: 0, outcomes.TIMEOUT: 0}
    for seed in eval_seeds(episodes):
        obs, done = env.reset(seed), False
        while not done:
            action = policy.act(obs, deterministic=True)[0]
            obs, _, term, trunc, outcome = env.step(action)
            done = term or trunc
        counts[outcome] += 1
    return {'success': counts[outcomes.GOAL] / episodes,
            'collision': counts[outcomes.COLLISION] / episodes}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--algorithm', default='sac')
    ap.add_argument('--steps', type=int, default=60_000)
    ap.add_argument('--n-step', type=int, default=1)
    ap.add_argument('--hidden', default='128,128')
    ap.add_argument('--batch', type=int, default=256)
    ap.add_argument('--utd', type=float, default=1.0)
    ap.add_argument('--gamma', type=float, default=0.99)
    ap.add_argument('--lr', type=float, default=3e-4)
    ap.add_argument('--learning-starts', type=int, default=2000)
    ap.add_argument('--seed', type=int, default=0)
    ap.add_argument('--eval-every', type=int, default=20_000)
    ap.add_argument('--eval-episodes', type=int, default=50)
    ap.add_argument('--label', default='')
    args = ap.parse_args()
    torch.set_num_threads(1)
    hidden = tuple(int(h) for h in args.hidden.split(','))
    cfg = LearnerConfig(algorithm=args.algorithm, hidden=hidden,
                        batch_size=args.batch, updates_per_step=args.utd, gamma=args.gamma,
                        lr=args.lr, learning_starts=args.learning_starts, seed=args.seed,
                        n_step=args.n_step)
    env = NavTask(seed=args.seed)
    learner = make_learner(cfg, env.obs_dim, 2)
    policy = Policy(env.obs_dim, 2, seed=args.seed)
    noise = np.random.default_rng([args.seed, 3])
    obs, seq, t0, curve = env.reset(), 0, time.monotonic(), []
    for step in range(1, args.steps + 1):
        action, logp, raw = policy.act(obs)
        if policy.actor is not None and policy.actor.kind == 'deterministic':
            raw = np.clip(raw + noise.normal(0, 0.1, 2), -1, 1).astype(np.float32)
        nxt, reward, term, trunc, _ = env.step(raw)
        learner.add('robot', seq, obs, raw, reward, nxt, term, trunc, policy.version, logp)
        seq += 1
        obs = env.reset() if (term or trunc) else nxt
        learner.update(learner.updates_due())
        if step % 200 == 0 and learner.updates:
            policy.load(learner.new_policy_version())
        if step % args.eval_every == 0 or step == args.steps:
            policy.load(learner.new_policy_version())
            point = {'label': args.label, 'steps': step, 'updates': learner.updates,
                     'wall_s': round(time.monotonic() - t0, 1),
                     **evaluate(policy, args.eval_episodes)}
            curve.append(point)
            print(json.dumps(point), flush=True)
    print(json.dumps({'label': args.label, 'final': curve[-1], 'config': vars(args)}),
          flush=True)


if __name__ == '__main__':
    main()
