#!/usr/bin/env python3
"""What the agent's observation costs per scan: the min-pooled sectors, the passages
(core/passages.py) and the closing speeds (core/motion.py), on real scans of the simulator
core.

Collects --scans scans of sim_node's lidar (360 beams) from robots standing at the start
of held-out episodes and turned every 30 degrees (random_obstacles), then times
scan_sectors and passage_sectors over them, --repeat passes, and prints one JSON line:
microseconds per scan, the median pass. passage_grid_us is the same passages through
grid_travel on the scan's points alone (the implementation before 2026-12-20), for
comparison; both give the same values (src/rl_nav_agent/test/test_passages.py).
closing_speeds_us compares each scan with the one before it in the batch, the robot 5 cm
further on and turned 0.1 rad between them.

    python benchmarks/bench_observation.py --scans 200 --repeat 5
"""

import argparse
import json
import math
import pathlib
import statistics
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
for package in ('rl_nav_tools', 'rl_nav_agent', 'rl_nav_sim', 'rl_nav_common'):
    sys.path.insert(0, str(ROOT / 'src' / package))

from rl_nav_agent.core.motion import closing_speeds  # noqa: E402
from rl_nav_agent.core.observation import ObservationConfig, scan_sectors  # noqa: E402
from rl_nav_agent.core.passages import grid_travel, headings, passage_sectors  # noqa: E402
from rl_nav_agent.core.shield import scan_points  # noqa: E402
from rl_nav_common.episodes import eval_seeds  # noqa: E402
from rl_nav_sim.physics.simulator import Simulator  # noqa: E402


def scans(n: int) -> tuple[list, object]:
    sim = Simulator('random_obstacles', 1, seed=0)
    out = []
    for seed in eval_seeds(100):
        sim.reset(0, seed=seed)
        for k in range(12):
            x, y, _ = (float(v) for v in sim.observe().poses[0])
            sim.reset(0, seed=seed, start=(x, y, k * math.pi / 6))
            out.append(sim.observe().scans[0].copy())
            if len(out) == n:
                return out, sim.lidar_cfg
    return out, sim.lidar_cfg


def per_scan_us(fn, batch, repeat: int) -> float:
    passes = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for r in batch:
            fn(r)
        passes.append((time.perf_counter() - t0) / len(batch) * 1e6)
    return statistics.median(passes)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--scans', type=int, default=200)
    ap.add_argument('--repeat', type=int, default=5)
    args = ap.parse_args()
    batch, lidar = scans(args.scans)
    cfg = ObservationConfig()
    geometry = (lidar.angle_min, lidar.angle_increment, lidar.range_min, lidar.range_max)
    sectors = per_scan_us(lambda r: scan_sectors(r, *geometry, cfg), batch, args.repeat)
    passages = per_scan_us(lambda r: passage_sectors(
        r, *geometry, cfg.sectors, cfg.fov, cfg.max_range, cfg.passage_radius),
        batch, args.repeat)
    angles = headings(cfg.sectors, cfg.fov)

    def by_grid(r):
        points = scan_points(r, *geometry, reach=cfg.max_range + cfg.passage_radius)
        travel = grid_travel(points, float(angles[0, 0]), cfg.fov / angles.size, angles.size,
                             cfg.passage_radius, cfg.max_range)
        return travel.reshape(angles.shape).max(axis=1) / cfg.max_range

    grid = per_scan_us(by_grid, batch, args.repeat)
    fields = dict(zip(('angle_min', 'angle_increment', 'range_min', 'range_max'), geometry))
    pairs = [({**fields, 'ranges': a}, {**fields, 'ranges': b})
             for a, b in zip(batch, batch[1:] + batch[:1])]
    motion = per_scan_us(lambda p: closing_speeds(
        p[0], p[1], (0.0, 0.0, 0.0), (0.05, 0.0, 0.1), 0.1, cfg.sectors, cfg.fov,
        cfg.max_range, 0.5), pairs, args.repeat)
    print(json.dumps({'scans': len(batch), 'beams': len(batch[0]), 'sectors': cfg.sectors,
                      'passage_radius': cfg.passage_radius,
                      'scan_sectors_us': round(sectors, 1),
                      'passage_sectors_us': round(passages, 1),
                      'passage_grid_us': round(grid, 1),
                      'closing_speeds_us': round(motion, 1)}))


if __name__ == '__main__':
    main()
