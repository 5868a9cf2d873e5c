#!/usr/bin/env python3
"""Which held-out seeds the policies of several runs fail: each run's eval.json (make demo's
evaluation in its simulator) read, and every seed that failed at least once counted.

    python benchmarks/hard_seeds.py runs/gate_s0 runs/main_s1 runs/main_s2
    python benchmarks/hard_seeds.py --min 5 runs/*/
"""

import argparse
import collections
import json
import pathlib


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('runs', nargs='+', help='run folders with an eval.json')
    ap.add_argument('--min', type=int, default=1, help='list seeds failed by at least this '
                    'many runs')
    args = ap.parse_args()
    failed, runs = collections.Counter(), []
    for run in args.runs:
        path = pathlib.Path(run) / 'eval.json'
        if not path.exists():
            continue
        result = json.loads(path.read_text())
        misses = {s: o for s, o in zip(result['seeds'], result['outcomes']) if o != 'goal'}
        failed.update(misses.keys())
        runs.append(run)
        print(f"{run}: success {result['success_rate']:.2f}, collision "
              f"{result['collision_rate']:.2f}, {len(misses)} failed")
    if not runs:
        raise SystemExit('no eval.json in the folders given')
    print(f'{len(runs)} runs; {len(failed)} seeds failed at least once')
    for k in (2, 3, 5, len(runs)):
        print(f'  failed in at least {k} runs: {sum(n >= k for n in failed.values())}')
    for seed, n in failed.most_common():
        if n >= args.min:
            print(f'  seed {seed}: failed in {n} of {len(runs)}')


if __name__ == '__main__':
    main()
