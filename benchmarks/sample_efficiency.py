#!/usr/bin/env python3
"""Sample efficiency of an off-policy configuration on the navigation task, in one process.

Trains with rl_nav's learner (the trainer's own code) on rl_nav_tools/nav_task.py (the
agent's observation, reward and episode code over the simulator core) for --steps
environment steps at a fixed update-to-data ratio, evaluating the deterministic policy on
the first --eval-episodes held-out seeds every --eval-every steps. Prints one JSON line per
evaluation and a final one. The figures are per step and per update, so runs may share
the cores; wall time is reported but is not the point (make demo gives wall-clock figures).

    python benchmarks/sample_efficiency.py --steps 120000 --utd 0.42 --n-step 3
    python benchmarks/sample_efficiency.py --n-step 5 --demos 60 --demo-fraction 0.25 --bc 1
"""

import argparse
import json
import pathlib
import sys

import torch

ROOT = pathlib.Path(__file__).resolve().parents[1]
for package in ('rl_nav_tools', 'rl_nav_agent', 'rl_nav_sim', 'rl_nav_common'):
    sys.path.insert(0, str(ROOT / 'src' / package))

from rl_nav_agent.core.observation import ObservationConfig  # noqa: E402
from rl_nav_agent.core.task import TaskConfig  # noqa: E402
from rl_nav_agent.training.learner import LearnerConfig  # noqa: E402
from rl_nav_common.episodes import EVAL_EPISODES  # noqa: E402
from rl_nav_tools.core_training import Ensemble, evaluate, train  # noqa: E402
from rl_nav_tools.demonstrations import expert_transitions  # noqa: E402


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
                    help='arc the sectors cover, rad, centred ahead (agent sector_fov)')
    ap.add_argument('--passage-radius', type=float,
                    default=ObservationConfig().passage_radius,
                    help="append each sector's passage for a disc of this radius, m "
                         '(agent passage_radius; 0 = none)')
    ap.add_argument('--eval-every', type=int, default=20_000)
    ap.add_argument('--eval-episodes', type=int, default=50)
    ap.add_argument('--demos', type=int, default=0,
                    help='expert demonstration episodes (rl_nav_tools/demonstrations.py)')
    ap.add_argument('--demo-noise', type=float, default=0.1)
    ap.add_argument('--demo-fraction', type=float, default=0.0,
                    help='minibatch share of demonstrations (0: demos into the replay buffer)')
    ap.add_argument('--bc', type=float, default=0.0, help='behaviour-cloning weight')
    ap.add_argument('--bc-updates', type=int, default=20_000)
    ap.add_argument('--step-cost', type=float, default=TaskConfig().step_cost)
    ap.add_argument('--collision-penalty', type=float,
                    default=TaskConfig().collision_penalty)
    ap.add_argument('--proximity-penalty', type=float, default=0.0)
    ap.add_argument('--proximity-distance', type=float,
                    default=TaskConfig().proximity_distance)
    ap.add_argument('--policy-averaging', type=float, default=0.0,
                    help='EMA rate of the published actor (also evaluates the latest one)')
    ap.add_argument('--min-linear-velocity', type=float,
                    default=TaskConfig().min_linear_velocity,
                    help='v at action -1, m/s (< 0: the robot can reverse)')
    ap.add_argument('--max-linear-velocity', type=float,
                    default=TaskConfig().max_linear_velocity, help='v at action +1, m/s')
    ap.add_argument('--stochastic-eval', action='store_true',
                    help='also evaluate the sampled (not only the mean) policy')
    ap.add_argument('--crossq', action='store_true',
                    help='SAC with CrossQ critics (batch normalisation, no target network)')
    ap.add_argument('--critic-layer-norm', action='store_true',
                    help="SAC: layer normalisation in the critics' hidden layers")
    ap.add_argument('--quantiles', type=int, default=0,
                    help='SAC: TQC quantile critics with this many quantiles (0 = off)')
    ap.add_argument('--quantiles-dropped', type=int, default=2,
                    help='TQC: largest target quantiles dropped per critic')
    ap.add_argument('--policy-delay', type=int, default=1,
                    help='SAC: critic updates per actor update')
    ap.add_argument('--time-feature', action='store_true',
                    help="observation: append the episode's elapsed steps / max_steps")
    ap.add_argument('--scan-history', type=int, default=0,
                    help="observation: append the sectors of this many previous steps")
    ap.add_argument('--sector-encoding', default='linear', choices=('linear', 'log'),
                    help='observation: sector distances linear or log-scaled')
    ap.add_argument('--stall-feature', action='store_true',
                    help='observation: append the steps since the last new closest approach '
                    'to the goal / max_steps')
    ap.add_argument('--shield-radius', type=float, default=TaskConfig().shield_radius,
                    help="the safety shield's protected disc, m (0 = off)")
    ap.add_argument('--shield-penalty', type=float, default=0.0,
                    help='reward penalty per step times the share of speed the shield cut')
    ap.add_argument('--lr-decay-updates', type=int, default=0,
                    help='the learning rate falls linearly over this many updates (0 = off)')
    ap.add_argument('--lr-final', type=float, default=0.1,
                    help='... to this fraction of --lr')
    ap.add_argument('--final-episodes', type=int, default=0,
                    help='also evaluate the final policy on this many held-out seeds '
                    '(deterministic; the first --eval-episodes of them are the curve\'s)')
    ap.add_argument('--progress', default='straight', choices=('straight', 'path', 'shortest'),
                    help="the reward's progress term: toward the goal in a straight line "
                    "(the agent's), or along the path on the world's map, priced by clearance "
                    "as the expert's (path) or by length alone (shortest); training only "
                    '(rl_nav_tools/nav_task.py), for the demonstrations too')
    ap.add_argument('--expert-weight', type=float, default=0.0,
                    help="SAC: cloning weight toward the map-aware expert's action in the "
                    'states the policy visits (algorithms/expert_labels.py; 0 = off)')
    ap.add_argument('--no-q-filter', action='store_true',
                    help="expert labels: clone every labelled row, not only where the critic "
                    "values the expert's action above the actor's")
    ap.add_argument('--replay-failed', type=float, default=0.0,
                    help='probability that a training episode replays a seed whose episode '
                    'failed (core/seed_replay.py; agent replay_failed; 0 = off)')
    ap.add_argument('--target-entropy', type=float, default=None,
                    help="SAC: the temperature's entropy target (default -dim(A) = -2)")
    ap.add_argument('--ensemble', default='',
                    help='also evaluate the mean action of the last K policies, taken every '
                    '--ensemble-every steps, on the --final-episodes seeds, for each K of '
                    'this comma-separated list (e.g. 4,8)')
    ap.add_argument('--ensemble-every', type=int, default=5000)
    ap.add_argument('--label', default='')
    args = ap.parse_args()
    if not 0 <= args.final_episodes <= EVAL_EPISODES:
        ap.error(f'--final-episodes: there are {EVAL_EPISODES} held-out seeds')
    torch.set_num_threads(1)
    cfg = LearnerConfig(algorithm=args.algorithm,
                        hidden=tuple(int(h) for h in args.hidden.split(',')),
                        batch_size=args.batch, updates_per_step=args.utd, gamma=args.gamma,
                        lr=args.lr, learning_starts=args.learning_starts, seed=args.seed,
                        n_step=args.n_step, demo_fraction=args.demo_fraction,
                        bc_weight=args.bc, bc_updates=args.bc_updates,
                        policy_averaging=args.policy_averaging, crossq=args.crossq,
                        lr_decay_updates=args.lr_decay_updates, lr_final=args.lr_final,
                        policy_delay=args.policy_delay, quantiles=args.quantiles,
                        quantiles_dropped=args.quantiles_dropped,
                        critic_layer_norm=args.critic_layer_norm,
                        expert_weight=args.expert_weight,
                        expert_q_filter=not args.no_q_filter,
                        target_entropy=args.target_entropy)
    obs_cfg = ObservationConfig(sectors=args.sectors, fov=args.fov,
                                time_feature=args.time_feature,
                                scan_history=args.scan_history,
                                stall_feature=args.stall_feature,
                                sector_encoding=args.sector_encoding,
                                passage_radius=args.passage_radius)
    task_cfg = TaskConfig(step_cost=args.step_cost, collision_penalty=args.collision_penalty,
                          proximity_penalty=args.proximity_penalty,
                          proximity_distance=args.proximity_distance,
                          min_linear_velocity=args.min_linear_velocity,
                          max_linear_velocity=args.max_linear_velocity,
                          shield_radius=args.shield_radius,
                          shield_penalty=args.shield_penalty)
    demos = list(expert_transitions(args.demos, 1000 + args.seed, args.demo_noise,
                                    obs_cfg=obs_cfg, task_cfg=task_cfg,
                                    progress=args.progress)) if args.demos else []
    snapshots, sizes = [], [int(k) for k in args.ensemble.split(',') if k]
    policy, curve = train(
        cfg, args.steps, obs_cfg, args.seed, demonstrations=demos, task_cfg=task_cfg,
        on_point=lambda p: print(json.dumps({'label': args.label, **p}), flush=True),
        eval_every=args.eval_every, eval_episodes=args.eval_episodes,
        stochastic_eval=args.stochastic_eval, progress=args.progress,
        replay_failed=args.replay_failed,
        snapshot_every=args.ensemble_every if sizes else 0, snapshots=snapshots)
    final = dict(curve[-1])
    if args.final_episodes:
        final[f'held_out_{args.final_episodes}'] = evaluate(
            policy, args.final_episodes, obs_cfg, task_cfg=task_cfg)
        for k in sizes:
            final[f'ensemble_{k}_held_out_{args.final_episodes}'] = evaluate(
                Ensemble(snapshots[-k:]), args.final_episodes, obs_cfg, task_cfg=task_cfg)
    print(json.dumps({'label': args.label, 'final': final, 'config': vars(args)}),
          flush=True)


if __name__ == '__main__':
    main()
