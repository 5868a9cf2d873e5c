"""benchmarks/sample_efficiency.py --save-policy: the final policy of a core run as a policy
file, so that the run's figures can be examined afterwards (benchmarks/unseen_worlds.py,
the agent's policy_file): it carries the run's observation layout and acts as the policy
whose figures the run printed."""

import json
import pathlib
import subprocess
import sys

from rl_nav_tools.learning.core_training import evaluate
from rl_nav_tools.run.robustness import load_run

ROOT = pathlib.Path(__file__).resolve().parents[1]


def test_the_saved_policy_carries_the_layout_and_scores_what_the_run_printed(tmp_path):
    path = tmp_path / 'final.npz'
    out = subprocess.run(
        [sys.executable, str(ROOT / 'benchmarks' / 'sample_efficiency.py'), '--steps', '600',
         '--learning-starts', '200', '--eval-episodes', '4', '--world', 'maze',
         '--trail-radius', '2.0', '--motion-scale', '0.5', '--save-policy', str(path)],
        capture_output=True, text=True, timeout=300, check=True).stdout
    final = json.loads(out.strip().splitlines()[-1])['final']
    policy, obs_cfg, _ = load_run(str(path))
    assert obs_cfg.trail_radius == 2.0 and obs_cfg.motion_scale == 0.5
    # the final version, the one the run evaluated last, not an earlier one
    assert policy.bundle.gradient_steps == final['updates'] > 0, final
    again = evaluate(policy, 4, obs_cfg, 'maze')
    assert (again['success'], again['collision']) == (final['success'], final['collision'])
    assert again['collision_kinds'] == final['collision_kinds']
