"""export_policy: a run's trained policy as a small, reviewable policy file (.npz), or as an
ONNX model for ONNX Runtime (C++ controllers, Python without this project).

    export_policy --run runs/demo --out policies/sac_random_obstacles.npz \\
        --command 'make demo DEMO_ARGS="--seed 0"'
    export_policy --run runs/demo --out runs/demo/policy.onnx --format onnx
    export_policy --policy policies/sac_random_obstacles.npz \\
        --out policies/sac_random_obstacles.onnx --format onnx

Takes the published actor of <run>/checkpoint.pt (what the demo evaluated; raw float32
arrays, no pickle), or the actor of a policy file (--policy), and records provenance in
the .npz: the command, the run's seed, budget, steps and updates and its evaluation
figures from <run>/summary.json. agent_node acts with a .npz (`-p policy_file:=...`);
`evaluate --checkpoint <file>.npz` evaluates it. The .onnx is the deterministic actor,
observation in, action out, with the observation layout in its metadata
(run/onnx_export.py; policies/README.md shows how to load it in C++ and Python). Never
overwrites an existing file; writes atomically.
"""

from __future__ import annotations

import argparse
import json
import pathlib
import sys

from rl_nav_agent.core.policy_file import load_policy, save_policy, write_new_file
from rl_nav_agent.core.weights import WeightsError
from rl_nav_agent.training.checkpoint import CheckpointError, load_checkpoint
from rl_nav_agent.training.learner import LearnerBase

SUMMARY_KEYS = ('world', 'simulator', 'budget_s', 'train_wall_s', 'env_steps',
                'gradient_steps', 'demonstrations', 'eval', 'cross_eval')


def write_onnx(bundle, out) -> pathlib.Path:
    """The bundle's actor as an ONNX file at out (FileExistsError if it exists)."""
    from rl_nav_tools.run.onnx_export import actor_model
    data = actor_model(bundle).SerializeToString()
    return write_new_file(out, lambda f: f.write(data))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    source = ap.add_mutually_exclusive_group(required=True)
    source.add_argument('--run', help='run folder with checkpoint.pt')
    source.add_argument('--policy', help='a policy file (.npz) to convert (--format onnx)')
    ap.add_argument('--out', required=True, help='file to create (.npz or .onnx)')
    ap.add_argument('--format', choices=('npz', 'onnx'), default='npz')
    ap.add_argument('--command', default='', help='the command that trained the run')
    ap.add_argument('--seed', type=int, help="the training seed (default: the run's "
                    'summary.json)')
    args = ap.parse_args(argv)
    if args.policy and args.format != 'onnx':
        ap.error('--policy converts a policy file: give --format onnx')
    try:
        if args.policy:
            bundle, _ = load_policy(args.policy)
        else:
            bundle = LearnerBase.policy_from_state(load_checkpoint(pathlib.Path(args.run)
                                                                   / 'checkpoint.pt'))
    except (CheckpointError, WeightsError, FileNotFoundError) as exc:
        print(f'export_policy: {exc}', file=sys.stderr)
        return 2
    if args.format == 'onnx':
        try:
            path = write_onnx(bundle, args.out)
        except (FileExistsError, WeightsError) as exc:
            print(f'export_policy: {exc}', file=sys.stderr)
            return 2
        print(f'export_policy: {path} ({path.stat().st_size / 1024:.0f} KiB, ONNX opset '
              f'17, {bundle.algorithm}, observation layout {bundle.observation_layout!r})')
        return 0
    run = pathlib.Path(args.run)
    summary_file = run / 'summary.json'
    summary = json.loads(summary_file.read_text()) if summary_file.exists() else {}
    provenance = {'command': args.command, 'run': run.name,
                  'seed': args.seed if args.seed is not None else summary.get('seed'),
                  **{k: summary[k] for k in SUMMARY_KEYS if k in summary}}
    try:
        path = save_policy(bundle, args.out, provenance)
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
