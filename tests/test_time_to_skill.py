"""benchmarks/time_to_skill.py (make bench-skill), the short version: its SB3 half trains for
a few seconds, keeps policies on its clock, evaluates them in worker processes exactly as in
this one, and reports the first time each success mark is reached. The figures themselves
come from the full run (docs/EXPERIMENTS.md), not from a test."""

import argparse
import json
import pathlib
import subprocess
import sys

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / 'benchmarks'))

import time_to_skill  # noqa: E402


def test_time_to_marks_is_the_first_point_at_or_over_each_mark():
    points = [{'wall_s': 10.0, 'success': 0.5}, {'wall_s': 20.0, 'success': 0.9},
              {'wall_s': 30.0, 'success': 0.85}, {'wall_s': 40.0, 'success': 0.96}]
    assert time_to_skill.time_to_marks(points) == {'80%': 20.0, '90%': 20.0, '95%': 40.0}
    assert time_to_skill.time_to_marks(points[:1]) == {'80%': None, '90%': None, '95%': None}


def test_a_policy_scores_the_same_in_a_worker_process_as_here():
    import torch
    from stable_baselines3 import SAC
    from rl_nav_tools.learning.gym_task import NavTaskEnv
    torch.manual_seed(3)
    args = argparse.Namespace(eval_episodes=3, demo_args='', eval_workers=2)
    configs = time_to_skill.demo_configs(args)
    model = SAC('MlpPolicy', NavTaskEnv(obs_cfg=configs[0], task_cfg=configs[1]),
                **time_to_skill.SB3_KWARGS)
    state = {k: v.numpy().copy() for k, v in model.policy.actor.state_dict().items()}
    here = time_to_skill.evaluate_actor(
        lambda o: model.predict(o, deterministic=True)[0], 3, configs)
    assert time_to_skill.evaluate_kept('sb3_sac', [state, state], args) == [here, here]


def test_a_shipped_rl_nav_policy_scores_the_same_in_a_worker_process():
    from rl_nav_agent.core.policy import Policy
    from rl_nav_agent.core.policy_file import load_policy
    bundle, _ = load_policy(ROOT / 'policies' / 'sac_random_obstacles.npz')
    args = argparse.Namespace(eval_episodes=4, demo_args='', eval_workers=2)
    policy = Policy(bundle.obs_dim, bundle.act_dim)
    policy.load(bundle)
    here = time_to_skill.evaluate_actor(lambda o: policy.act(o, deterministic=True)[0], 4,
                                        time_to_skill.demo_configs(args))
    assert here['success'] >= 0.75                  # the shipped policy drives (98 / 0 %)
    assert time_to_skill.evaluate_kept('rl_nav', [bundle], args) == [here]


def test_the_sb3_half_keeps_policies_on_its_clock_and_reports_the_marks(tmp_path):
    out = tmp_path / 'tts.json'
    done = subprocess.run(
        [sys.executable, str(ROOT / 'benchmarks' / 'time_to_skill.py'), '--only', 'sb3',
         '--sb3-budget', '12', '--every', '5', '--eval-episodes', '2', '--out', str(out)],
        capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    result = json.loads(out.read_text())
    points = result['sb3_sac']['points']
    walls = [p['wall_s'] for p in points]
    assert len(points) >= 2 and walls == sorted(walls) and walls[0] >= 5.0
    assert walls[-1] <= 12.0 + 5.0                  # the clock stopped at the budget
    assert all(0.0 <= p['success'] <= 1.0 and 0.0 <= p['collision'] <= 1.0 for p in points)
    assert np.all(np.diff([p['env_steps'] for p in points]) >= 0)
    assert result['sb3_sac']['time_to'] == time_to_skill.time_to_marks(points)
    last = json.loads(done.stdout.strip().splitlines()[-1])
    assert last == {'time_to_success': {'sb3_sac': result['sb3_sac']['time_to']}}
