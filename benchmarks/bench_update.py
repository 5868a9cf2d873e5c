#!/usr/bin/env python3
"""Cost of one SAC update on this machine, per configuration: ms per update and samples/s,
for network widths, batch sizes, torch threads and torch.compile. One JSON line per
configuration. Run it alone (nothing else timed at the same time).

    python benchmarks/bench_update.py --hidden 128,256 --batch 256,1024 --threads 1,2
    python benchmarks/bench_update.py --compile      # also the torch.compile'd update
    python benchmarks/bench_update.py --adam fused,foreach   # Adam's fused kernel or not
"""

import argparse
import json
import pathlib
import sys
import time

import numpy as np
import torch

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / 'src' / 'rl_nav_agent'))

from rl_nav_agent.algorithms.replay_buffer import ReplayBuffer  # noqa: E402
from rl_nav_agent.algorithms.sac import SAC, SACConfig  # noqa: E402

OBS, ACT = 25, 2


def filled_buffer(n=20_000):
    buf = ReplayBuffer(OBS, ACT, n)
    rng = np.random.default_rng(0)
    for _ in range(n):
        buf.add(rng.normal(size=OBS), rng.uniform(-1, 1, ACT), rng.normal(),
                rng.normal(size=OBS), False)
    return buf


def flops_per_update(hidden, batch):
    """Multiply-adds x 2 of the update's matrix products (forward 1x, backward 2x)."""
    def mlp(inp, out):
        sizes = [inp, *hidden, out]
        return sum(a * b for a, b in zip(sizes[:-1], sizes[1:]))
    actor, q = mlp(OBS, 2 * ACT), mlp(OBS + ACT, 1)
    # target: actor fwd + 2 q fwd; critic: 2 q fwd+bwd; actor step: actor fwd+bwd, 2 q fwd+bwd
    macs = actor + 2 * q + 2 * q * 3 + actor * 3 + 2 * q * 3
    return 2 * macs * batch


def use_adam(sac, implementation):
    """Rebuild the SAC's optimisers with Adam's 'fused' (the default) or 'foreach' kernel."""
    if implementation == 'fused':
        return
    kind = {'foreach': {'foreach': True}, 'loop': {'foreach': False}}[implementation]
    for name in ('actor_opt', 'critic_opt', 'alpha_opt'):
        old = getattr(sac, name)
        params = [p for group in old.param_groups for p in group['params']]
        setattr(sac, name, torch.optim.Adam(params, lr=old.param_groups[0]['lr'], **kind))


def measure(hidden, batch, threads, compiled, seconds, buf, adam='fused'):
    torch.set_num_threads(threads)
    sac = SAC(OBS, ACT, SACConfig(hidden=hidden, batch_size=batch))
    use_adam(sac, adam)
    update = sac.update
    t_compile = 0.0
    if compiled:
        t0 = time.perf_counter()
        update = torch.compile(sac.update)
        update(buf.sample(batch))
        t_compile = time.perf_counter() - t0
    for _ in range(20):
        update(buf.sample(batch))
    n, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        update(buf.sample(batch))
        n += 1
    dt = (time.perf_counter() - t0) / n
    return {'hidden': list(hidden), 'batch': batch, 'threads': threads, 'compiled': compiled,
            'adam': adam,
            'ms_per_update': round(dt * 1e3, 3), 'updates_per_s': round(1 / dt, 1),
            'samples_per_s': round(batch / dt), 'gflops': round(
                flops_per_update(hidden, batch) / dt / 1e9, 1),
            'compile_s': round(t_compile, 1)}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--hidden', default='128,256', help='widths (two layers each)')
    ap.add_argument('--batch', default='256,512,1024')
    ap.add_argument('--threads', default='1')
    ap.add_argument('--compile', action='store_true')
    ap.add_argument('--adam', default='fused', help='fused, foreach and/or loop')
    ap.add_argument('--seconds', type=float, default=5.0)
    args = ap.parse_args()
    buf = filled_buffer()
    for width in (int(w) for w in args.hidden.split(',')):
        for batch in (int(b) for b in args.batch.split(',')):
            for threads in (int(t) for t in args.threads.split(',')):
                for compiled in ((False, True) if args.compile else (False,)):
                    for adam in args.adam.split(','):
                        print(json.dumps(measure((width, width), batch, threads, compiled,
                                                 args.seconds, buf, adam)), flush=True)


if __name__ == '__main__':
    main()
