#!/usr/bin/env python3
"""make bench-sim: simulator throughput, printed as one JSON line.

- core: headless Simulator.step, 1 robot, 360 beams, the 30-obstacle random world, against
  the same physics with a per-beam pymunk segment_query_first loop as the lidar;
- core with 4 robots (separate arenas) stepped together, aggregate robot-steps/s;
- ROS lockstep: sim_node + a trivial controller process (benchmarks/controller.py),
  against a raw two-process rclpy LaserScan <-> Twist ping-pong (benchmarks/pingpong.py);
  1 robot and 4 robots in one sim_node;
- the second simulator (kinematic_sim: no physics engine, 216-beam 270-degree lidar): its
  core step and scan, and its node in lockstep with the same controller.
"""

import argparse
import json
import math
import os
import pathlib
import platform
import random
import signal
import subprocess
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / 'src' / 'rl_nav_sim'))

import numpy as np  # noqa: E402
import pymunk  # noqa: E402

from rl_nav_sim.kinematic.simulator import KinematicSim  # noqa: E402
from rl_nav_sim.physics.simulator import Simulator  # noqa: E402


def rate(fn, seconds: float) -> float:
    fn()   # warm-up
    n, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        fn()
        n += 1
    return n / (time.perf_counter() - t0)


def core_figures(seconds: float) -> dict:
    sim = Simulator('random_obstacles', n_robots=1, seed=1)
    sim.reset(0, seed=1)
    cmd = np.array([[0.2, 0.3]])
    ours = rate(lambda: sim.step(cmd), seconds)
    segs, _, circles, _ = sim._static_geometry()
    pose = sim.arenas[0].poses()
    scans = rate(lambda: sim.lidar.cast(pose[:, :2], pose[:, 2], segs, circles=circles),
                 seconds)

    # the same step, with the lidar done beam by beam with pymunk's segment query
    naive = Simulator('random_obstacles', n_robots=1, seed=1)
    naive.reset(0, seed=1)
    arena = naive.arenas[0]
    angles = naive.lidar_cfg.beam_angles()
    rmax = naive.lidar_cfg.range_max
    own = pymunk.ShapeFilter(group=1)
    dt = naive.config.control_period / naive.config.substeps

    def naive_step():
        for _ in range(naive.config.substeps):
            arena.substep([(0.2, 0.3)], dt)
        x, y, th = arena.poses()[0]
        out = np.full(len(angles), np.inf)
        for k, a in enumerate(angles):
            hit = arena.space.segment_query_first(
                (x, y), (x + rmax * math.cos(a + th), y + rmax * math.sin(a + th)), 0.0, own)
            if hit is not None:
                out[k] = hit.alpha * rmax
        return out
    per_beam = rate(naive_step, seconds)

    four = Simulator('random_obstacles', n_robots=4, seed=1)
    cmd4 = np.tile(cmd, (4, 1))
    four_rate = rate(lambda: four.step(cmd4), seconds) * 4
    return {'core_steps_per_s': round(ours), 'lidar_us_per_scan': round(1e6 / scans, 1),
            'per_beam_loop_steps_per_s': round(per_beam),
            'core_speedup_vs_per_beam': round(ours / per_beam, 2),
            'core_4_robots_robot_steps_per_s': round(four_rate),
            'core_4_vs_1_robot': round(four_rate / ours, 2),
            'obstacles': len(sim.arenas[0].world.obstacles), 'beams': len(angles),
            **kinematic_figures(seconds)}


def kinematic_figures(seconds: float) -> dict:
    kin = KinematicSim('random_obstacles', seed=1)
    kin.reset(seed=1)
    steps = rate(lambda: kin.step(0.2, 0.3), seconds)
    circles = kin.circles_now()
    scans = rate(lambda: kin.lidar.scan(kin.pose, kin._segments, circles), seconds)
    return {'kinematic_core_steps_per_s': round(steps),
            'kinematic_lidar_us_per_scan': round(1e6 / scans, 1),
            'kinematic_beams': kin.lidar_cfg.beams}


def executable(pkg, name):
    path = ROOT / 'ros_ws' / 'install' / pkg / 'lib' / pkg / name
    if not path.exists():
        raise SystemExit(f'{path} missing: run make setup first')
    return str(path)


def run_pair(background, foreground, timeout):
    """Start background, run foreground to completion, SIGINT background; foreground JSON."""
    bg = subprocess.Popen(background, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        out = subprocess.run(foreground, capture_output=True, text=True, timeout=timeout)
    finally:
        bg.send_signal(signal.SIGINT)
        try:
            bg.wait(15)
        except subprocess.TimeoutExpired:
            bg.kill()
    lines = [ln for ln in out.stdout.splitlines() if ln.startswith('{')]
    if not lines:
        raise RuntimeError(f'{foreground[0]} printed no figures:\n{out.stdout}\n{out.stderr}')
    return json.loads(lines[-1])


def ros_figures(seconds: float) -> dict:
    py = sys.executable
    here = pathlib.Path(__file__).resolve().parent
    timeout = seconds + 60
    pp = run_pair([py, str(here / 'pingpong.py'), 'server'],
                  [py, str(here / 'pingpong.py'), 'client', '--duration', str(seconds)], timeout)
    sim = [executable('rl_nav_sim', 'sim_node'), '--ros-args', '-p', 'world:=random_obstacles',
           '-p', 'lockstep_timeout:=1.0', '--log-level', 'warn']
    one = run_pair(sim, [py, str(here / 'controller.py'), '--duration', str(seconds)], timeout)
    four = run_pair(sim + ['-p', 'n_robots:=4'],
                    [py, str(here / 'controller.py'), '--robots', '4',
                     '--duration', str(seconds)], timeout)
    kin = [executable('rl_nav_sim', 'kinematic_sim'), '--ros-args', '-p',
           'world:=random_obstacles', '-p', 'lockstep_timeout:=1.0', '--log-level', 'warn']
    kin_one = run_pair(kin, [py, str(here / 'controller.py'), '--duration', str(seconds)],
                       timeout)
    return {'pingpong_round_trips_per_s': round(pp['rate']),
            'ros_kinematic_lockstep_steps_per_s': round(kin_one['rate']),
            'ros_lockstep_steps_per_s': round(one['rate']),
            'ros_lockstep_vs_pingpong': round(one['rate'] / pp['rate'], 2),
            'ros_4_robots_robot_steps_per_s': round(four['rate']),
            'ros_4_vs_1_robot': round(four['rate'] / one['rate'], 2)}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--seconds', type=float, default=3.0, help='measuring time per figure')
    ap.add_argument('--core-only', action='store_true', help='skip the ROS figures')
    args = ap.parse_args()
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    os.environ.setdefault('ROS_DOMAIN_ID', str(random.randint(101, 200)))
    figures = {'machine': f'{os.cpu_count()} cpu, Python {platform.python_version()}'}
    figures.update(core_figures(args.seconds))
    if not args.core_only:
        figures.update(ros_figures(args.seconds))
    print(json.dumps(figures), flush=True)


if __name__ == '__main__':
    main()
