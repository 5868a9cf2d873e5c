"""export_policy: a run's trained policy as a small, reviewable policy file (.npz).

    export_policy --run runs/demo --out policies/sac_random_obstacles.npz \\
        --command 'make demo DEMO_ARGS="--seed 0"'

Takes the published actor of <run>/checkpoint.pt (what the demo evaluated; raw float32
arrays, no pickle), and records provenance in the file: the command, the run's seed,
budget, steps and updates and its evaluation figures from <run>/summary.json. agent_node
acts with it (`-p policy_file:=...`); `evaluate --checkpoint <file>.npz` evaluates it.
Never overwrites an existing file.
"""

from __future__ import annotations

import argparse
import json
import pathlib
import sys

from rl_nav_agent.core.policy_file import load_policy, save_policy
from rl_nav_agent.training.checkpoint import CheckpointError, load_checkpoint
from rl_nav_agent.training.learner import LearnerBase

SUMMARY_KEYS = ('world', 'simulator', 'budget_s', 'train_wall_s', 'env_steps',
                'gradient_steps', 'demonstrations', 'eval', 'cross_eval')


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--run', required=True, help='run folder with checkpoint.pt')
    ap.add_argument('--out', required=True, help='policy file to create (.npz)')
    ap.add_argument('--command', default='', help='the command that trained the run')
    ap.add_argument('--seed', type=int, help="the training seed (default: the run's "
                    'summary.json)')
    args = ap.parse_args(argv)
    run = pathlib.Path(args.run)
    try:
        state = load_checkpoint(run / 'checkpoint.pt')
    except (CheckpointError, FileNotFoundError) as exc:
        print(f'export_policy: {exc}', file=sys.stderr)
        return 2
    summary_file = run / 'summary.json'
    summary = json.loads(summary_file.read_text()) if summary_file.exists() else {}
    provenance = {'command': args.command, 'run': run.name,
                  'seed': args.seed if args.seed is not None else summary.get('seed'),
                  **{k: summary[k] for k in SUMMARY_KEYS if k in summary}}
    try:
        path = save_policy(LearnerBase.policy_from_state(state), args.out, provenance)
    except FileExistsError as exc:
        print(f'export_policy: {exc}', file=sys.stderr)
        return 2
    bundle, _ = load_policy(path)                   # read back: what agents will load
    size = path.stat().st_size
    print(f'export_policy: {path} ({size / 1024:.0f} KiB, {bundle.algorithm}, '
          f'{sum(t.size for t in bundle.tensors.values())} parameters, '
          f'{bundle.gradient_steps} updates)')
    return 0


if __name__ == '__main__':
    sys.exit(main())
