#!/usr/bin/env python3
"""make bench-skill: wall seconds until the evaluation success reaches 80 %, 90 % and 95 %,
for rl_nav through ROS and for stable-baselines3 SAC in one process, on the same task.

- rl_nav: `demo` with its defaults (sim_node, agent_node and trainer_node as processes,
  demonstrations made inside the budget, early stop at the target, then its own
  evaluations; runs/<--name>/ and runs/<--name>.demo.log), `--budget` seconds. This
  process listens to the latched policy_weights topic and keeps the policy current at
  every `--every` seconds after the demo started, and the final one.
- stable-baselines3: SAC on rl_nav_tools.learning.gym_task.NavTaskEnv (the agent's own observation,
  reward and episode code over the same simulator core, with the demo's agent parameters:
  its lidar sectors over the front 270 degrees), the same network ([128, 128]),
  batch 256, learning_starts 2000, both cores (torch threads 2), SB3's other defaults
  (one update per step); its actor is copied every `--every` seconds of training time.
- Afterwards (not on the clock), each kept policy is evaluated, deterministic, on the
  first `--eval-episodes` held-out seeds in the simulator core (`--eval-workers`
  processes at once). The first time at which success reaches a mark is the time to that
  mark.

The two runs go one after the other, alone on the machine. Prints one JSON line per
evaluated policy and a final summary line (also written to --out).

    python benchmarks/time_to_skill.py                   # 600 s rl_nav, 1200 s SB3
    python benchmarks/time_to_skill.py --only sb3 --sb3-budget 300
"""

import argparse
import copy
import json
import os
import pathlib
import random
import subprocess
import sys
import time

import torch

ROOT = pathlib.Path(__file__).resolve().parents[1]
MARKS = (0.8, 0.9, 0.95)


def demo_configs(args):
    """(ObservationConfig, TaskConfig) of the demo's agent with these --demo-args: the task
    both systems learn and are evaluated on."""
    from rl_nav_tools.run.demo import agent_configs, parse
    return agent_configs(parse(args.demo_args.split()).agent_overrides)


def evaluate_actor(act, episodes: int, configs) -> dict:
    """Success / collision of act(obs) -> action on the first held-out seeds."""
    from rl_nav_agent.core import outcomes
    from rl_nav_common.episodes import eval_seeds
    from rl_nav_tools.learning.nav_task import NavTask
    obs_cfg, task_cfg = configs
    env = NavTask(seed=12345, obs_cfg=obs_cfg, task_cfg=task_cfg)
    counts = {outcomes.GOAL: 0, outcomes.COLLISION: 0, outcomes.TIMEOUT: 0}
    for seed in eval_seeds(episodes):
        obs, done = env.reset(seed), False
        while not done:
            obs, _, term, trunc, outcome = env.step(act(obs))
            done = term or trunc
        counts[outcome] = counts.get(outcome, 0) + 1
    return {'success': counts[outcomes.GOAL] / episodes,
            'collision': counts[outcomes.COLLISION] / episodes}


SB3_KWARGS = {'policy_kwargs': {'net_arch': [128, 128]}, 'batch_size': 256,
              'learning_starts': 2000, 'device': 'cpu'}


def _evaluate_kept(job) -> dict:
    """One kept policy's evaluation (run in a worker process): ('rl_nav', PolicyBundle)
    or ('sb3_sac', the actor's state as numpy arrays)."""
    system, payload, episodes, demo_args = job
    torch.set_num_threads(1)
    configs = demo_configs(argparse.Namespace(demo_args=demo_args))
    if system == 'rl_nav':
        from rl_nav_agent.core.policy import Policy
        policy = Policy(payload.obs_dim, payload.act_dim)
        policy.load(payload)
        return evaluate_actor(lambda o: policy.act(o, deterministic=True)[0], episodes,
                              configs)
    from stable_baselines3 import SAC
    from rl_nav_tools.learning.gym_task import NavTaskEnv
    model = SAC('MlpPolicy', NavTaskEnv(obs_cfg=configs[0], task_cfg=configs[1]),
                **SB3_KWARGS)
    model.policy.actor.load_state_dict({k: torch.from_numpy(v) for k, v in payload.items()})
    return evaluate_actor(lambda o: model.predict(o, deterministic=True)[0], episodes,
                          configs)


def evaluate_kept(system: str, payloads: list, args) -> list[dict]:
    """_evaluate_kept of each payload, in order, on --eval-workers processes."""
    jobs = [(system, p, args.eval_episodes, args.demo_args) for p in payloads]
    if args.eval_workers <= 1:
        return [_evaluate_kept(j) for j in jobs]
    import concurrent.futures
    import multiprocessing
    with concurrent.futures.ProcessPoolExecutor(
            args.eval_workers, mp_context=multiprocessing.get_context('spawn')) as pool:
        return list(pool.map(_evaluate_kept, jobs))


def time_to_marks(points) -> dict:
    return {f'{m:.0%}': next((p['wall_s'] for p in points if p['success'] >= m), None)
            for m in MARKS}


# ---- rl_nav through ROS ---------------------------------------------------------------
def run_rl_nav(args) -> list:
    import rclpy
    from rl_nav_agent.nodes.messages import msg_to_bundle
    from rl_nav_common.qos import LATCHED
    from rl_nav_msgs.msg import PolicyWeights

    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    os.environ.setdefault('ROS_DOMAIN_ID', str(random.SystemRandom().randint(1, 100)))
    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node('time_to_skill', context=context)
    latest = {}
    node.create_subscription(PolicyWeights, 'policy_weights',
                             lambda m: latest.update(msg=m, at=time.monotonic()), LATCHED)
    executor = rclpy.executors.SingleThreadedExecutor(context=context)
    executor.add_node(node)
    demo = ROOT / 'ros_ws' / 'install' / 'rl_nav_tools' / 'lib' / 'rl_nav_tools' / 'demo'
    cmd = [str(demo), '--name', args.name, '--runs', args.runs, '--budget', str(args.budget),
           '--seed', str(args.seed), '--fresh', *args.demo_args.split()]
    start = time.monotonic()
    log = open(pathlib.Path(args.runs) / f'{args.name}.demo.log', 'w')
    proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT)
    kept, mark = [], args.every

    def keep():
        """The current policy, stamped with the time it arrived (at most ~1 s after the
        trainer made it: it publishes every 200 updates)."""
        if 'msg' in latest and (not kept or kept[-1][1].version != latest['msg'].version):
            kept.append((round(latest['at'] - start, 1), latest['msg']))

    while proc.poll() is None:           # (the demo's evaluation publishes no new policy)
        executor.spin_once(timeout_sec=0.1)
        if time.monotonic() - start >= mark:
            keep()
            mark += args.every
    keep()                               # the final policy
    log.close()
    node.destroy_node()
    rclpy.shutdown(context=context)
    points = []
    results = evaluate_kept('rl_nav', [msg_to_bundle(msg) for _, msg in kept], args)
    for (wall, msg), result in zip(kept, results):
        point = {'system': 'rl_nav', 'wall_s': wall, 'policy_version': msg.version,
                 'updates': msg.gradient_steps, 'env_steps': msg.env_steps, **result}
        print(json.dumps(point), flush=True)
        points.append(point)
    return points


# ---- stable-baselines3 in one process ------------------------------------------------
def run_sb3(args) -> list:
    from stable_baselines3 import SAC
    from stable_baselines3.common.callbacks import BaseCallback
    from rl_nav_tools.learning.gym_task import NavTaskEnv

    torch.set_num_threads(2)

    class Snapshots(BaseCallback):
        def __init__(self):
            super().__init__()
            self.kept, self.paused, self.mark = [], 0.0, args.every

        def _on_training_start(self):
            self.start = time.monotonic()

        def clock(self):
            return time.monotonic() - self.start - self.paused

        def _on_step(self):
            if self.clock() >= self.mark:
                t0 = time.monotonic()
                self.kept.append((round(self.clock(), 1), self.num_timesteps,
                                  copy.deepcopy(self.model.policy.actor.state_dict())))
                self.paused += time.monotonic() - t0
                self.mark += args.every
            return self.clock() < args.sb3_budget

    configs = demo_configs(args)                    # the demo's observation and task
    env = NavTaskEnv(seed=args.seed, obs_cfg=configs[0], task_cfg=configs[1])
    model = SAC('MlpPolicy', env, seed=args.seed, verbose=0, **SB3_KWARGS)
    snaps = Snapshots()
    model.learn(total_timesteps=10 ** 8, callback=snaps)
    if not snaps.kept or snaps.kept[-1][1] != model.num_timesteps:     # the final policy
        snaps.kept.append((round(snaps.clock(), 1), model.num_timesteps,
                           copy.deepcopy(model.policy.actor.state_dict())))
    points = []
    states = [{k: v.detach().cpu().numpy().copy() for k, v in state.items()}
              for _, _, state in snaps.kept]
    for (wall, steps, _), result in zip(snaps.kept, evaluate_kept('sb3_sac', states, args)):
        point = {'system': 'sb3_sac', 'wall_s': wall, 'env_steps': steps, **result}
        print(json.dumps(point), flush=True)
        points.append(point)
    return points


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--budget', type=float, default=600.0, help="rl_nav's demo budget, s")
    ap.add_argument('--sb3-budget', type=float, default=1200.0, help='SB3 training, s')
    ap.add_argument('--every', type=float, default=15.0, help='seconds between policies kept')
    ap.add_argument('--eval-episodes', type=int, default=50)
    ap.add_argument('--eval-workers', type=int, default=2, help='processes evaluating the '
                    'kept policies (after both runs, off the clock)')
    ap.add_argument('--seed', type=int, default=0)
    ap.add_argument('--only', choices=('rl_nav', 'sb3'), default=None)
    ap.add_argument('--name', default='time_to_skill', help="rl_nav's run folder name")
    ap.add_argument('--runs', default='runs')
    ap.add_argument('--out', default='runs/time_to_skill.json')
    ap.add_argument('--demo-args', default='', help="more demo arguments (a smoke test: "
                    "'--eval-episodes 2 --demonstrations 3 --cross-eval none')")
    args = ap.parse_args()
    result = {'config': vars(args)}
    if args.only in (None, 'rl_nav'):
        points = run_rl_nav(args)
        result['rl_nav'] = {'time_to': time_to_marks(points), 'points': points}
    if args.only in (None, 'sb3'):
        points = run_sb3(args)
        result['sb3_sac'] = {'time_to': time_to_marks(points), 'points': points}
    summary = {k: v['time_to'] for k, v in result.items() if k != 'config'}
    ours, theirs = (result.get(k, {}).get('time_to', {}).get('90%') for k in ('rl_nav',
                                                                              'sb3_sac'))
    if ours and 'sb3_sac' in result:
        summary['speed-up at 90 %'] = (round(theirs / ours, 2) if theirs else
                                       f'> {round(args.sb3_budget / ours, 2)} (SB3 never '
                                       f'reached 90 % in {args.sb3_budget:.0f} s)')
    pathlib.Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    pathlib.Path(args.out).write_text(json.dumps(result, indent=2))
    print(json.dumps({'time_to_success': summary}), flush=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
