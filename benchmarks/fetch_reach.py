#!/usr/bin/env python3
"""FetchReach (gymnasium-robotics on MuJoCo, sparse reward: 0 within 5 cm of the goal, -1
otherwise), the course study's own task: rl_nav's learners against stable-baselines3 with
HER, at the same step budget and hyper-parameters (issue #32, point 1).

rl_nav's side is core_training.train on learning/goal_task.py's GoalTask: the trainer's
learner spine and algorithm code, the agent's Policy acting, HER relabelling with the
environment's own compute_reward, observations scaled by running statistics
(normalize_observations). stable-baselines3's side is its SAC / TD3 / DDPG with
HerReplayBuffer and VecNormalize, as the rl-zoo3 runs it. Both take rl-zoo3 2.9.2's
FetchReach hyper-parameters (hyperparams/sac.yml, FetchReach-v1; the zoo has none for TD3
or DDPG, which take the same, with Gaussian action noise of std 0.1): buffer 1e6, batch
256, gamma 0.95, learning rate 1e-3, learning_starts 1000, [64, 64], HER future with 4
goals, observations normalised (--raw-observations measures what that does). rl_nav
publishes its actor to the acting policy every 50 steps (an episode) as its nodes do,
where stable-baselines3 acts with the latest one. rl_nav's PPO (no HER) runs at the trainer's
defaults with the zoo's discount and network.

The budget is 8,000 environment steps by default, not the zoo's 20,000: on seed 0 at
20,000 both sides' SAC + HER held 100 % from 4,000 (ours) and 6,000 steps (SB3) on, and
on these two cores a test of 100 episodes (5,000 MuJoCo steps) costs about as much as
2,000 training steps, so the longer budget only repeats 100 % at twice the cost
(`--steps 20000 --out runs/fetch_reach_20k` runs it).

Every `--eval-every` steps the deterministic policy runs 100 test episodes on held-out
reset seeds (1,000,000 on, never a training seed), the same for both sides; success is
is_success at an episode's last step. One JSON per cell (side, algorithm, HER or not,
seed) in --out; cells that exist are not run again (--rerun). Prints the table.

    make fetch-reach                                     # SB3 and ours, SAC/TD3/DDPG + HER
    make fetch-reach FETCH_ARGS="--sides ours --algorithms sac,td3,ddpg,ppo --her no"
    python benchmarks/fetch_reach.py --table-only
"""

from __future__ import annotations

import argparse
import itertools
import json
import pathlib
import time

import numpy as np
import torch

ROOT = pathlib.Path(__file__).resolve().parents[1]
OFF_POLICY = ('sac', 'td3', 'ddpg')
ZOO = {'buffer_size': 1_000_000, 'batch_size': 256, 'gamma': 0.95, 'learning_rate': 1e-3,
       'learning_starts': 1000, 'hidden': (64, 64)}
NOISE = 0.1
PUBLISH_EVERY = 50
CRITIC_EPISODES = 20        # held-out episodes of the critic's estimate (critic_probe)


def cell_name(side: str, algorithm: str, her: bool, seed: int, raw: bool = False,
              tuned: bool = False, raw_rewards: bool = False) -> str:
    return (f'{side}_{algorithm}_{"her" if her else "plain"}{"_raw" if raw else ""}'
            f'{"_rawrewards" if raw_rewards else ""}{"_tuned" if tuned else ""}_s{seed}')


def run_ours(algorithm: str, her: bool, seed: int, steps: int, eval_every: int,
             episodes: int, raw: bool = False, tuned: dict | None = None,
             quiet: bool = False) -> list[dict]:
    """The evaluation curve of one run; `tuned` replaces the zoo's settings it names. TD3
    and DDPG points also hold the critic's estimate and the return (goal_task.critic_probe)."""
    from rl_nav_agent.training.learner import LearnerConfig
    from rl_nav_tools.learning.core_training import train
    from rl_nav_tools.learning.goal_task import GoalTask, critic_probe
    if algorithm == 'ppo':      # its own rollouts and scaling; the zoo's discount and net
        cfg = LearnerConfig(algorithm='ppo', seed=seed, gamma=ZOO['gamma'],
                            hidden=ZOO['hidden'])
    else:
        cfg = LearnerConfig(algorithm=algorithm, seed=seed, her=her, n_step=1,
                            normalize_observations=not raw, **{**ZOO, **(tuned or {})})
    _, curve = train(cfg, steps, env=GoalTask(seed=seed), seed=seed, noise=NOISE,
                     eval_every=eval_every, eval_episodes=episodes,
                     publish_every=PUBLISH_EVERY,
                     probe=(critic_probe(cfg.gamma, CRITIC_EPISODES)
                            if algorithm in ('td3', 'ddpg') else None),
                     on_point=None if quiet else lambda p: print(
                         f'  {p["steps"]:>6} steps: {p["success"]:.0%}', flush=True))
    kept = ('steps', 'success', 'wall_s', 'q_estimate', 'true_return')
    return [{k: p[k] for k in kept if k in p} for p in curve]


def sb3_success(model, normalizer, episodes: int) -> float:
    from rl_nav_common.episodes import eval_seeds
    from rl_nav_tools.learning.goal_task import make_env
    env, successes = make_env(), 0
    for seed in eval_seeds(episodes):
        obs, _ = env.reset(seed=seed)
        done = False
        while not done:
            batch = normalizer.normalize_obs({k: v[None] for k, v in obs.items()})
            action, _ = model.predict(batch, deterministic=True)
            obs, _, terminated, truncated, info = env.step(action[0])
            done = terminated or truncated
        successes += bool(info['is_success'])
    env.close()
    return successes / episodes


def run_sb3(algorithm: str, her: bool, seed: int, steps: int, eval_every: int,
            episodes: int, raw: bool = False, raw_rewards: bool = False) -> list[dict]:
    """The evaluation curve of one run; raw: VecNormalize off; raw_rewards: it scales
    observations only, as ours does (rl_nav never scales rewards)."""
    import stable_baselines3 as sb3
    from stable_baselines3 import HerReplayBuffer
    from stable_baselines3.common.noise import NormalActionNoise
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize
    from rl_nav_tools.learning.goal_task import make_env
    env = VecNormalize(DummyVecEnv([make_env]), gamma=ZOO['gamma'], norm_obs=not raw,
                       norm_reward=not (raw or raw_rewards))
    env.seed(seed)
    kwargs = {k: ZOO[k] for k in ('buffer_size', 'batch_size', 'gamma', 'learning_rate',
                                  'learning_starts')}
    if her:
        kwargs.update(replay_buffer_class=HerReplayBuffer, replay_buffer_kwargs={
            'n_sampled_goal': 4, 'goal_selection_strategy': 'future'})
    if algorithm != 'sac':
        kwargs['action_noise'] = NormalActionNoise(np.zeros(4), NOISE * np.ones(4))
    model = getattr(sb3, algorithm.upper())(
        'MultiInputPolicy', env, policy_kwargs={'net_arch': list(ZOO['hidden'])}, seed=seed,
        verbose=0, **kwargs)
    curve, t0, done = [], time.monotonic(), 0
    while done < steps:
        chunk = min(eval_every, steps - done)
        model.learn(chunk, reset_num_timesteps=False)
        done += chunk
        success = sb3_success(model, env, episodes)
        curve.append({'steps': done, 'success': success,
                      'wall_s': round(time.monotonic() - t0, 1)})
        print(f'  {done:>6} steps: {success:.0%}', flush=True)
    return curve


def first_reaching(curve: list[dict], level: float):
    return next((p['steps'] for p in curve if p['success'] >= level), None)


def table(out: pathlib.Path) -> str:
    """Markdown: per (side, algorithm, HER) the final success of each seed, their mean,
    and the steps at which each seed's evaluations first reached 90 %."""
    groups = {}
    for path in sorted(out.glob('ours_*.json')) + sorted(out.glob('sb3_*.json')):
        cell = json.loads(path.read_text())
        observations = 'raw' if cell.get('raw') else 'normalised'
        if cell['side'] == 'sb3' and not cell.get('raw'):
            observations += ', rewards raw' if cell.get('raw_rewards') else ', rewards scaled'
        groups.setdefault((cell['steps'], observations, cell['side'], cell['algorithm'],
                           cell['her'], 'tuned' in cell), []).append(cell)
    lines = ['| budget (steps) | side | algorithm | HER | settings | scaling | '
             'final success per seed | mean | steps to 90 % per seed |',
             '| --- | --- | --- | --- | --- | --- | --- | --- | --- |']
    for (budget, observations, side, algorithm, her, tuned), cells in sorted(groups.items()):
        cells.sort(key=lambda c: c['seed'])
        finals = [c['curve'][-1]['success'] for c in cells]
        reach = [first_reaching(c['curve'], 0.9) for c in cells]
        lines.append(
            f'| {budget:,} | {side} | {algorithm} | {"yes" if her else "no"} | '
            f'{"tuned" if tuned else "zoo"} | {observations} | '
            + ', '.join(f's{c["seed"]} {f:.0%}' for c, f in zip(cells, finals))
            + f' | {np.mean(finals):.0%} | '
            + ', '.join('not reached' if r is None else f'{r:,}' for r in reach) + ' |')
    return '\n'.join(lines)


def critic_table(out: pathlib.Path) -> str:
    """Markdown: per (algorithm, HER) of rl_nav's TD3 and DDPG cells, each seed's critic
    estimate against the return at every evaluation (goal_task.critic_probe), the final
    policy's gap and the mean gap over all of them; empty if no cell holds the estimates."""
    groups = {}
    for path in sorted(out.glob('ours_*.json')):
        cell = json.loads(path.read_text())
        if 'q_estimate' in cell['curve'][-1] and not cell.get('raw') and \
                'tuned' not in cell:
            groups.setdefault((cell['algorithm'], cell['her']), []).append(cell)
    if not groups:
        return ''
    lines = ['| algorithm | HER | Q(s0, a0) / discounted return per evaluation, per seed | '
             'final policy: Q - return per seed | mean Q - return, all points |',
             '| --- | --- | --- | --- | --- |']
    for (algorithm, her), cells in sorted(groups.items()):
        cells.sort(key=lambda c: c['seed'])
        gaps = [p['q_estimate'] - p['true_return'] for c in cells for p in c['curve']]
        seeds = '; '.join(f's{c["seed"]} ' + ', '.join(
            f'{p["q_estimate"]:.1f} / {p["true_return"]:.1f}' for p in c['curve'])
            for c in cells)
        last = [(c['seed'], c['curve'][-1]) for c in cells]
        final = ', '.join(f's{seed} {p["q_estimate"] - p["true_return"]:+.2f}'
                          for seed, p in last)
        lines.append(f'| {algorithm} | {"yes" if her else "no"} | {seeds} | {final} | '
                     f'{np.mean(gaps):+.2f} |')
    return '\n'.join(lines)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    p.add_argument('--sides', default='sb3,ours', help='sb3, ours or both')
    p.add_argument('--algorithms', default='sac,td3,ddpg',
                   help='of sac, td3, ddpg (both sides) and ppo (ours: no HER)')
    p.add_argument('--her', default='yes', choices=('yes', 'no', 'both'))
    p.add_argument('--seeds', default='0,1,2')
    p.add_argument('--steps', type=int, default=8_000,
                   help="environment steps a run (the zoo's is 20,000)")
    p.add_argument('--eval-every', type=int, default=2_000)
    p.add_argument('--episodes', type=int, default=100, help='test episodes an evaluation')
    p.add_argument('--out', type=pathlib.Path, default=ROOT / 'runs' / 'fetch_reach')
    p.add_argument('--raw-observations', action='store_true',
                   help='no running normalisation (ours: normalize_observations false; SB3: '
                        'VecNormalize off), to measure what it does')
    p.add_argument('--raw-rewards', action='store_true',
                   help="SB3's VecNormalize scales observations but not rewards, as ours does "
                        '(rl_nav never scales rewards): what reward scaling does to SB3')
    p.add_argument('--rerun', action='store_true', help='run cells that exist again')
    p.add_argument('--table-only', action='store_true')
    args = p.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    if not args.table_only:
        torch.set_num_threads(1)            # one core each: two runs can share the machine
        hers = {'yes': [True], 'no': [False], 'both': [True, False]}[args.her]
        sides, algorithms = args.sides.split(','), args.algorithms.split(',')
        for side in sides:
            if side not in ('sb3', 'ours'):
                p.error(f'--sides: {side!r} is neither sb3 nor ours')
        for algorithm in algorithms:
            if algorithm not in OFF_POLICY + ('ppo',):
                p.error(f'--algorithms: {algorithm!r} is not one of sac, td3, ddpg, ppo')
        # a seed of every cell first: a run stopped early has each variant once
        for seed in (int(s) for s in args.seeds.split(',')):
            for side, algorithm, her in itertools.product(sides, algorithms, hers):
                if algorithm == 'ppo' and (her or side == 'sb3'):
                    continue                 # HER is off-policy; SB3 checks off-policy ones
                raw_rewards = args.raw_rewards and side == 'sb3'
                path = args.out / (cell_name(side, algorithm, her, seed,
                                             args.raw_observations,
                                             raw_rewards=raw_rewards) + '.json')
                if path.exists() and not args.rerun:
                    kept = json.loads(path.read_text())
                    if (kept['steps'], kept['episodes']) != (args.steps, args.episodes):
                        p.error(f"{path} holds a run of {kept['steps']:,} steps and "
                                f"{kept['episodes']} test episodes, not {args.steps:,} and "
                                f'{args.episodes}: --rerun, or another --out')
                    continue
                print(f'{path.stem}:', flush=True)
                if side == 'ours':
                    curve = run_ours(algorithm, her, seed, args.steps, args.eval_every,
                                     args.episodes, args.raw_observations)
                else:
                    curve = run_sb3(algorithm, her, seed, args.steps, args.eval_every,
                                    args.episodes, args.raw_observations, raw_rewards)
                cell = {'side': side, 'algorithm': algorithm, 'her': her, 'seed': seed,
                        'raw': args.raw_observations, 'raw_rewards': raw_rewards,
                        'steps': args.steps, 'episodes': args.episodes, 'curve': curve}
                write_cell(path, cell)
    print(table(args.out))
    critics = critic_table(args.out)
    if critics:
        print('\nThe critic against the returns (TD3 and DDPG; goal_task.critic_probe):\n'
              + critics)


def write_cell(path: pathlib.Path, cell: dict):
    tmp = path.with_suffix('.tmp')      # whole or not at all: a stopped run leaves no cell
    tmp.write_text(json.dumps(cell, indent=1))
    tmp.replace(path)


if __name__ == '__main__':
    main()
