"""benchmarks/maze_traps.py, the timeouts diagnostic: at the task's own steps its episodes
are core_training.evaluate's (the same held-out seeds, outcomes and policy), and an episode
counted trapped is one that failed without getting nearer its goal along the map's path."""

import pathlib
import sys

from rl_nav_tools.learning.core_training import evaluate
from rl_nav_tools.run.robustness import load_run

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / 'benchmarks'))
import maze_traps  # noqa: E402

POLICY = str(ROOT / 'policies' / 'sac_random_obstacles.npz')


def test_at_the_tasks_steps_it_counts_what_evaluate_counts(capsys):
    summary = maze_traps.main([POLICY, '--world', 'maze', '--episodes', '6',
                               '--max-steps', '400'])
    policy, obs_cfg, task_cfg = load_run(POLICY)
    rates = evaluate(policy, 6, obs_cfg, 'maze', task_cfg)
    assert summary['goals_within_400'] == round(6 * rates['success'])
    assert summary['collisions'] == round(6 * rates['collision'])
    failed = [line for line in capsys.readouterr().out.splitlines() if '"seed"' in line]
    assert len(failed) == 6 - summary['goals_within_400']
    assert summary['trapped'] <= len(failed)


def test_the_expert_drives_the_same_episodes_without_a_policy(capsys):
    summary = maze_traps.main(['--expert', '--world', 'maze', '--episodes', '4'])
    assert summary['run'] == 'expert' and summary['goals_within_400'] == 4, summary
    assert summary['trapped'] == 0 and 0.3 < summary['speed'] < 0.5, summary
    assert 0 < summary['goal_steps_median'] <= summary['goal_steps_p95'] <= 400
