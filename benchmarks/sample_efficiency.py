#!/usr/bin/env python3
"""Sample efficiency of an off-policy configuration on the navigation task, in one process.

Trains with rl_nav's learner (the trainer's own code) on rl_nav_tools/learning/nav_task.py (the
agent's observation, reward and episode code over the simulator core) for --steps
environment steps at a fixed update-to-data ratio, evaluating the deterministic policy on
the first --eval-episodes held-out seeds every --eval-every steps. Prints one JSON line per
evaluation and a final one. The figures are per step and per update, so runs may share
the cores; wall time is reported but is not the point (make demo gives wall-clock figures).

    python benchmarks/sample_efficiency.py --steps 120000 --utd 0.42 --n-step 3
    python benchmarks/sample_efficiency.py --n-step 5 --demos 60 --demo-fraction 0.25
    python benchmarks/sample_efficiency.py --world mixed --motion-scale 0.5 \
        --final-episodes 100 --final-worlds moving_obstacles,crowd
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

from rl_nav_agent.core.observation import ObservationConfig  # noqa: E402
from rl_nav_agent.core.policy_file import save_policy  # noqa: E402
from rl_nav_agent.core.task import PROGRESSES, TaskConfig  # noqa: E402
from rl_nav_agent.training.learner import LearnerConfig  # noqa: E402
from rl_nav_common.episodes import EVAL_EPISODES  # noqa: E402
from rl_nav_tools.learning.core_training import evaluate, train  # noqa: E402
from rl_nav_tools.learning.demonstrations import expert_transitions  # noqa: E402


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
    ap.add_argument('--sectors', type=int, default=20, help='lidar sectors in the observation')
    ap.add_argument('--fov', type=float, default=ObservationConfig().fov,
                    help='arc the sectors cover, rad, centred ahead (ObservationConfig.fov; '
                    'agent_node has the front 270 degrees)')
    ap.add_argument('--passage-radius', type=float,
                    default=ObservationConfig().passage_radius,
                    help="append each sector's passage for a disc of this radius, m "
                         '(agent passage_radius; 0 = none)')
    ap.add_argument('--eval-every', type=int, default=20_000)
    ap.add_argument('--eval-episodes', type=int, default=50)
    ap.add_argument('--demos', type=int, default=0,
                    help='expert demonstration episodes (rl_nav_tools/learning/demonstrations.py)')
    ap.add_argument('--demo-noise', type=float, default=0.1)
    ap.add_argument('--demo-fraction', type=float, default=0.0,
                    help='minibatch share of demonstrations (0: demos into the replay buffer)')
    ap.add_argument('--step-cost', type=float, default=TaskConfig().step_cost)
    ap.add_argument('--collision-penalty', type=float,
                    default=TaskConfig().collision_penalty)
    ap.add_argument('--max-linear-velocity', type=float,
                    default=TaskConfig().max_linear_velocity, help='v at action +1, m/s')
    ap.add_argument('--stochastic-eval', action='store_true',
                    help='also evaluate the sampled (not only the mean) policy')
    ap.add_argument('--motion-scale', type=float, default=0.0,
                    help="observation: append each sector's closing and lateral speeds, "
                    'm/s / this (core/motion.py; 0 = none)')
    ap.add_argument('--trail-radius', type=float, default=0.0,
                    help='observation: append where the robot has been within this, m '
                    '(core/trail.py; 0 = none)')
    ap.add_argument('--progress', default=TaskConfig().progress, choices=PROGRESSES,
                    help="the reward's progress: the straight distance or the map's path")
    ap.add_argument('--shield-radius', type=float, default=TaskConfig().shield_radius,
                    help="the safety shield's protected disc, m (0 = off)")
    ap.add_argument('--evasion-horizon', type=float, default=TaskConfig().evasion_horizon,
                    help='evasion among moving objects in training and evaluation, s '
                    '(core/evasion.py; 0 = off)')
    ap.add_argument('--final-evasion-horizons', default='',
                    help='comma-separated evasion horizons (s) the final policy is also '
                    'evaluated at, in every final world (evasion at deployment only)')
    ap.add_argument('--final-episodes', type=int, default=0,
                    help='also evaluate the final policy on this many held-out seeds '
                    '(deterministic; the first --eval-episodes of them are the curve\'s)')
    ap.add_argument('--world', default='random_obstacles',
                    help='training (and evaluation) world, e.g. mixed')
    ap.add_argument('--final-worlds', default='',
                    help='comma-separated worlds the final policy is also evaluated in, on '
                    '--final-episodes held-out seeds each (e.g. moving_obstacles,crowd)')
    ap.add_argument('--save-policy', default='',
                    help='write the final policy to this policy file (.npz; '
                    'benchmarks/unseen_worlds.py and the agent take it)')
    ap.add_argument('--label', default='')
    args = ap.parse_args()
    if not 0 <= args.final_episodes <= EVAL_EPISODES:
        ap.error(f'--final-episodes: there are {EVAL_EPISODES} held-out seeds')
    torch.set_num_threads(1)
    cfg = LearnerConfig(algorithm=args.algorithm,
                        hidden=tuple(int(h) for h in args.hidden.split(',')),
                        batch_size=args.batch, updates_per_step=args.utd, gamma=args.gamma,
                        learning_rate=args.lr, learning_starts=args.learning_starts,
                        seed=args.seed, n_step=args.n_step, demo_fraction=args.demo_fraction)
    obs_cfg = ObservationConfig(sectors=args.sectors, fov=args.fov,
                                motion_scale=args.motion_scale,
                                trail_radius=args.trail_radius,
                                passage_radius=args.passage_radius)
    task_cfg = TaskConfig(step_cost=args.step_cost, collision_penalty=args.collision_penalty,
                          max_linear_velocity=args.max_linear_velocity,
                          shield_radius=args.shield_radius, progress=args.progress,
                          evasion_horizon=args.evasion_horizon)
    demos = list(expert_transitions(args.demos, 1000 + args.seed, args.demo_noise, args.world,
                                    obs_cfg=obs_cfg, task_cfg=task_cfg)) if args.demos else []
    policy, curve = train(
        cfg, args.steps, obs_cfg, args.seed, demonstrations=demos, task_cfg=task_cfg,
        on_point=lambda p: print(json.dumps({'label': args.label, **p}), flush=True),
        eval_every=args.eval_every, eval_episodes=args.eval_episodes,
        stochastic_eval=args.stochastic_eval, world=args.world)
    final = dict(curve[-1])
    if args.save_policy:
        bundle = dataclasses.replace(policy.bundle, observation_layout=obs_cfg.layout)
        save_policy(bundle, args.save_policy, provenance={
            'tool': 'benchmarks/sample_efficiency.py', 'config': vars(args)})
    if args.final_episodes:
        final[f'held_out_{args.final_episodes}'] = evaluate(
            policy, args.final_episodes, obs_cfg, args.world, task_cfg=task_cfg)
        worlds = [w for w in args.final_worlds.split(',') if w]
        for world in worlds:
            final[f'{world}_{args.final_episodes}'] = evaluate(
                policy, args.final_episodes, obs_cfg, world, task_cfg=task_cfg)
        for h in filter(None, args.final_evasion_horizons.split(',')):
            evading = dataclasses.replace(task_cfg, evasion_horizon=float(h))
            for world in [args.world, *worlds]:
                final[f'{world}_{args.final_episodes}_evasion{h}'] = evaluate(
                    policy, args.final_episodes, obs_cfg, world, task_cfg=evading)
    print(json.dumps({'label': args.label, 'final': final, 'config': vars(args)}),
          flush=True)


if __name__ == '__main__':
    main()
