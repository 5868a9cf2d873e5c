#!/usr/bin/env python3
"""make bench-learn: learner throughput and learning quality, printed as one JSON line.

1. SAC gradient steps/s, networks [256, 256], batch 256, observation 25 / action 2, one
   torch thread: rl_nav's SAC against stable-baselines3's SAC in the same process.
2. End-to-end: env steps/s and updates/s while sim_node + agent_node + trainer_node train
   (a short run through the launcher).
3. Pendulum-v1 at rl-zoo budgets (SAC, TD3, DDPG 20k steps; PPO, TRPO, Q-Prop 100k): mean
   return of the final policy over 10 episodes, rl_nav against stable-baselines3 (TRPO:
   sb3-contrib's, same hyper-parameters; Q-Prop has no counterpart there), for --seeds
   seeds. Only the Pendulum part: `--algorithms trpo,qprop --skip-e2e`.
"""

import argparse
import json
import os
import pathlib
import random
import sys
import tempfile
import time

import gymnasium as gym
import numpy as np
import torch

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / 'src' / 'rl_nav_agent'))

from rl_nav_agent.training.learner import ON_POLICY, LearnerConfig, make_learner  # noqa: E402
from rl_nav_agent.core.policy import Policy  # noqa: E402
from rl_nav_tools.learning.core_training import learn  # noqa: E402
from rl_nav_agent.algorithms.replay_buffer import ReplayBuffer  # noqa: E402
from rl_nav_agent.algorithms.sac import SAC, SACConfig  # noqa: E402

OBS, ACT = 25, 2


def ours_sac_rate(seconds):
    sac = SAC(OBS, ACT, SACConfig(hidden=(256, 256), batch_size=256))
    buf = ReplayBuffer(OBS, ACT, 20_000)
    rng = np.random.default_rng(0)
    for _ in range(10_000):
        buf.add(rng.normal(size=OBS), rng.uniform(-1, 1, ACT), rng.normal(),
                rng.normal(size=OBS), False)
    for _ in range(20):
        sac.update(buf.sample(256))
    n, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        sac.update(buf.sample(256))
        n += 1
    return n / (time.perf_counter() - t0)


class DummyEnv(gym.Env):
    observation_space = gym.spaces.Box(-10, 10, (OBS,), np.float32)
    action_space = gym.spaces.Box(-1, 1, (ACT,), np.float32)

    def reset(self, *, seed=None, options=None):
        return np.zeros(OBS, np.float32), {}

    def step(self, action):
        return np.zeros(OBS, np.float32), 0.0, False, False, {}


def sb3_sac_rate(seconds):
    from stable_baselines3 import SAC as SB3SAC
    from stable_baselines3.common.logger import configure
    model = SB3SAC('MlpPolicy', DummyEnv(), policy_kwargs={'net_arch': [256, 256]},
                   batch_size=256, buffer_size=20_000, learning_starts=0, device='cpu')
    model.set_logger(configure(None, []))
    rng = np.random.default_rng(0)
    for _ in range(10_000):
        model.replay_buffer.add(rng.normal(size=(1, OBS)), rng.normal(size=(1, OBS)),
                                rng.uniform(-1, 1, (1, ACT)), np.array([rng.normal()]),
                                np.array([False]), [{}])
    model._current_progress_remaining = 1.0
    model.train(gradient_steps=20, batch_size=256)
    n, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        model.train(gradient_steps=10, batch_size=256)
        n += 10
    return n / (time.perf_counter() - t0)


def end_to_end(seconds, trainer_params=(), agent_params=()):
    import rclpy
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    from rl_nav_tools.run.launcher import Launcher
    from rl_nav_msgs.msg import TrainingStats
    run = pathlib.Path(tempfile.mkdtemp(prefix='bench_learn_'))
    launcher = Launcher(run / 'logs')
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    node = rclpy.create_node('bench_learn', context=ctx)
    stats = []
    node.create_subscription(TrainingStats, 'training_stats', stats.append,
                             QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE))
    ex = rclpy.executors.SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    try:
        launcher.start('sim', 'rl_nav_sim', 'sim_node', ros_args=['--log-level', 'warn'])
        launcher.start('trainer', 'rl_nav_agent', 'trainer_node', ros_args=[
            '-p', f'run_dir:={run}', '-p', 'hidden:=[256, 256]', '-p', 'stats_period:=1.0',
            '-p', 'learning_starts:=1000', *[a for kv in trainer_params for a in ('-p', kv)]])
        launcher.start('agent', 'rl_nav_agent', 'agent_node',
                       ros_args=[a for kv in agent_params for a in ('-p', kv)])
        deadline = time.monotonic() + seconds + 30
        while time.monotonic() < deadline:
            ex.spin_once(timeout_sec=0.1)
            if stats and stats[0].env_steps and len(stats) > seconds:
                break
    finally:
        launcher.stop_all()
        node.destroy_node()
        rclpy.shutdown(context=ctx)
    if len(stats) < 3:
        return {'end_to_end_error': 'no training statistics received'}
    a, b = stats[len(stats) // 3], stats[-1]
    wall = len(stats) - len(stats) // 3 - 1          # one statistics message per second
    return {'e2e_env_steps_per_s': round((b.env_steps - a.env_steps) / max(wall, 1), 1),
            'e2e_updates_per_s': round((b.gradient_steps - a.gradient_steps) / max(wall, 1),
                                       1)}


# ---- Pendulum-v1 ------------------------------------------------------------------------
BUDGETS = {'sac': 20_000, 'td3': 20_000, 'ddpg': 20_000, 'ppo': 100_000, 'trpo': 100_000,
           'qprop': 100_000}
# TRPO on both sides (rl-zoo's Pendulum-v1 settings, without gSDE, which rl_nav lacks):
# rollouts of 1024, gamma 0.9, GAE 0.95, max KL 0.01, 10 CG iterations, damping 0.1, line
# search 10 x 0.8, value function 20 passes of minibatches of 128 at lr 1e-3
TRPO = {'n_steps': 1024, 'gamma': 0.9, 'epochs': 20, 'minibatch_size': 128, 'learning_rate': 1e-3}


def evaluate_gym(env, act, episodes=10, seed=10_000):
    total = []
    for k in range(episodes):
        obs, _ = env.reset(seed=seed + k)
        done, ret = False, 0.0
        while not done:
            obs, r, term, trunc, _ = env.step(act(obs))
            ret += r
            done = term or trunc
        total.append(ret)
    return float(np.mean(total))


def ours_pendulum(algorithm, seed, obs_norm=True):
    env = gym.make('Pendulum-v1')
    scale = float(env.action_space.high[0])
    on_policy = algorithm in ON_POLICY
    settings = dict(hidden=(64, 64) if on_policy else (256, 256),
                    learning_starts=1000 if not on_policy else 0, seed=seed,
                    learning_rate=1e-3 if not on_policy else 3e-4, n_steps=1024, epochs=10,
                    minibatch_size=64, gamma=0.98 if not on_policy else 0.9)
    settings.update(TRPO if algorithm in ('trpo', 'qprop') else {})
    cfg = LearnerConfig(algorithm=algorithm, **settings)
    learner = make_learner(cfg, 3, 1)
    if on_policy and not obs_norm:       # raw observations, as stable-baselines3's
        learner.algo.obs_rms = None
    policy = Policy(3, 1, seed=seed)
    if on_policy:
        policy.load(learner.new_policy_version())
    rng = np.random.default_rng(seed)
    obs, _ = env.reset(seed=seed)
    for step in range(BUDGETS[algorithm]):
        actions, logps, raws = policy.step(obs.astype(np.float32)[None], True, 0.1, rng)
        nxt, r, term, trunc, _ = env.step(np.clip(actions[0], -1, 1) * scale)
        learner.add('p', step, obs, raws[0], r, nxt, term, trunc, policy.version,
                    float(logps[0]))
        obs = env.reset()[0] if (term or trunc) else nxt
        learn(learner, policy, step, on_policy, publish_every=250)
    policy.load(learner.new_policy_version())
    return evaluate_gym(env, lambda o: np.clip(policy.act(o.astype(np.float32), True)[0],
                                               -1, 1) * scale)


def sb3_pendulum(algorithm, seed):
    import stable_baselines3 as sb3
    env = gym.make('Pendulum-v1')
    kwargs = {'seed': seed, 'device': 'cpu', 'verbose': 0}
    if algorithm == 'trpo':
        from sb3_contrib import TRPO as SB3TRPO
        model = SB3TRPO('MlpPolicy', env, n_steps=TRPO['n_steps'], gamma=TRPO['gamma'],
                        gae_lambda=0.95, target_kl=0.01, cg_max_steps=10, cg_damping=0.1,
                        line_search_shrinking_factor=0.8, line_search_max_iter=10,
                        n_critic_updates=TRPO['epochs'], batch_size=TRPO['minibatch_size'],
                        learning_rate=TRPO['lr'], **kwargs)
        model.learn(BUDGETS[algorithm])
        return evaluate_gym(env, lambda o: model.predict(o, deterministic=True)[0])
    cls = {'sac': sb3.SAC, 'td3': sb3.TD3, 'ddpg': sb3.DDPG, 'ppo': sb3.PPO}[algorithm]
    if algorithm == 'ppo':       # rl-zoo hyperparameters for Pendulum-v1
        kwargs.update(n_steps=1024, gae_lambda=0.95, gamma=0.9, n_epochs=10, ent_coef=0.0,
                      learning_rate=1e-3, clip_range=0.2, use_sde=True, sde_sample_freq=4)
    else:
        kwargs.update(learning_rate=1e-3, learning_starts=1000, gamma=0.98)
    model = cls('MlpPolicy', env, **kwargs)
    model.learn(BUDGETS[algorithm])
    return evaluate_gym(env, lambda o: model.predict(o, deterministic=True)[0])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--seconds', type=float, default=20.0, help='per throughput figure')
    ap.add_argument('--seeds', type=int, default=2, help='Pendulum seeds per algorithm')
    ap.add_argument('--algorithms', default='sac,td3,ddpg,ppo')
    ap.add_argument('--skip-pendulum', action='store_true')
    ap.add_argument('--no-obs-norm', action='store_true',
                    help="Pendulum: rl_nav's on-policy learners without their running "
                    'observation normalisation')
    ap.add_argument('--skip-e2e', action='store_true')
    ap.add_argument('--skip-update-rate', action='store_true',
                    help='skip part 1 (the update rate against stable-baselines3)')
    ap.add_argument('--trainer-param', action='append', default=[],
                    help="name:=value for the end-to-end trainer (repeatable)")
    ap.add_argument('--agent-param', action='append', default=[],
                    help="name:=value for the end-to-end agent (repeatable), e.g. "
                    'motion_scale:=0.5')
    args = ap.parse_args()
    torch.set_num_threads(1)
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    os.environ.setdefault('ROS_DOMAIN_ID', str(random.randint(101, 200)))
    out = {'machine': f'{os.cpu_count()} cpu, torch {torch.__version__}, 1 thread'}
    if not args.skip_update_rate:
        ours = ours_sac_rate(args.seconds)
        out['sac_updates_per_s'] = round(ours, 1)
        try:
            theirs = sb3_sac_rate(args.seconds)
            out['sb3_sac_updates_per_s'] = round(theirs, 1)
            out['sac_update_speedup_vs_sb3'] = round(ours / theirs, 2)
        except ImportError:
            out['sb3'] = 'not installed (pip install stable-baselines3)'
    if not args.skip_e2e:
        out.update(end_to_end(args.seconds, args.trainer_param, args.agent_param))
        out['e2e_trainer_params'] = args.trainer_param
        out['e2e_agent_params'] = args.agent_param
    if not args.skip_pendulum:
        for algorithm in args.algorithms.split(','):
            mine = [ours_pendulum(algorithm, s, not args.no_obs_norm)
                    for s in range(args.seeds)]
            out[f'pendulum_{algorithm}_return'] = round(float(np.mean(mine)), 1)
            out[f'pendulum_{algorithm}_returns'] = [round(r, 1) for r in mine]
            if 'sb3' not in out and algorithm != 'qprop':
                base = [sb3_pendulum(algorithm, s) for s in range(args.seeds)]
                out[f'pendulum_{algorithm}_sb3_return'] = round(float(np.mean(base)), 1)
                out[f'pendulum_{algorithm}_sb3_returns'] = [round(r, 1) for r in base]
        out['pendulum_seeds'] = args.seeds
        out['pendulum_budgets'] = {a: BUDGETS[a] for a in args.algorithms.split(',')}
    print(json.dumps(out), flush=True)


if __name__ == '__main__':
    main()
