"""perturbation.py: each perturbation acts as described (and only when set), on its own and
through the simulator cores."""

import dataclasses
import math

import numpy as np
import pytest

from rl_nav_sim.kinematic.simulator import KinematicSim
from rl_nav_sim.perturbation import PerturbationConfig, Perturber, offset_scan
from rl_nav_sim.physics.simulator import Simulator

N = 360
INC = 2 * math.pi / N
A0 = -math.pi


def perturber(**kw) -> Perturber:
    return Perturber(PerturbationConfig(**kw), 1, 0.1, np.random.default_rng(0))


def test_off_by_default_and_bad_values_refused_with_the_name():
    assert PerturbationConfig().active() == {}
    cfg = PerturbationConfig.from_values({'command_latency': 2, 'lidar_offset_error': [0.1, 0],
                                          'world': 'maze'})
    assert cfg.active() == {'command_latency': 2, 'lidar_offset_error': (0.1, 0)}
    for bad in ({'lidar_dropout': 1.5}, {'wheel_slip': -0.1}, {'command_latency': -1},
                {'period_jitter': 1.0}, {'lidar_noise_fraction': math.nan}):
        with pytest.raises(ValueError, match=next(iter(bad))):
            PerturbationConfig(**bad)
    clean = perturber()
    ranges = np.linspace(0.5, 3.0, N).astype(np.float32)
    assert np.array_equal(clean.scan(0, ranges, A0, INC), ranges)
    assert clean.odometry(0, (1.0, 2.0, 0.3), (0.2, 0.0)) == ((1.0, 2.0, 0.3), (0.2, 0.0))
    assert clean.commands([[0.3, 0.5]]).tolist() == [[0.3, 0.5]] and clean.duration() == 0.1


def test_a_late_command_moves_the_robot_steps_later_in_both_cores():
    for latency in (0, 2):
        p = perturber(command_latency=latency)
        applied = [p.commands([[0.4, 0.0]])[0, 0] for _ in range(4)]
        assert applied == [0.0] * latency + [0.4] * (4 - latency)
        for core in (Simulator('empty_room', seed=0), KinematicSim('empty_room', seed=0)):
            p = perturber(command_latency=latency)
            moved = []
            for _ in range(4):
                c = p.commands([[0.4, 0.0]])
                if isinstance(core, Simulator):
                    before = core.observe().poses[0, :2].copy()
                    after = core.step(c).poses[0, :2]
                else:
                    before = np.array(core.pose[:2])
                    after = np.array(core.step(*c[0]).pose[:2])
                moved.append(float(np.hypot(*(after - before))) > 1e-4)
            assert moved == [False] * latency + [True] * (4 - latency), (core, latency)
    p = perturber(command_latency=1)
    p.commands([[0.4, 0.0]])
    p.reset(0, (0, 0, 0))                                  # a reset drops what is in flight
    assert p.commands([[0.1, 0.0]])[0, 0] == 0.0


def test_acceleration_limit_and_wheel_slip_shape_what_the_wheels_get():
    p = perturber(acceleration_limit=1.0)
    v = [p.commands([[0.5, 1.0]])[0, 0] for _ in range(7)]
    assert v == pytest.approx([0.1, 0.2, 0.3, 0.4, 0.5, 0.5, 0.5])
    assert p.commands([[0.0, 0.0]])[0, 0] == pytest.approx(0.4)     # braking too
    p = perturber(wheel_slip=0.2)
    got = np.array([p.commands([[0.5, -1.0]])[0] for _ in range(500)])
    assert (got[:, 0] <= 0.5).all() and (got[:, 0] >= 0.4 - 1e-9).all()
    assert got[:, 0].mean() == pytest.approx(0.45, abs=0.01)
    assert np.allclose(got[:, 1] / got[:, 0], -2.0)                  # the same factor


def test_jitter_varies_how_far_a_step_moves_while_the_clock_stays_regular():
    p = perturber(period_jitter=0.5)
    durations = [p.duration() for _ in range(200)]
    assert min(durations) >= 0.05 and max(durations) <= 0.15 and np.std(durations) > 0.02
    sim = KinematicSim('empty_room', seed=0)
    steps = []
    for d in (0.05, 0.15):
        before = np.array(sim.pose[:2])
        obs = sim.step(0.3, 0.0, d)
        steps.append(float(np.hypot(*(np.array(obs.pose[:2]) - before))))
    assert steps[1] > 2 * steps[0] and sim.time == pytest.approx(0.2)


def test_range_noise_grows_with_range_and_dropouts_read_nan_inf_or_zero():
    p = perturber(lidar_noise_fraction=0.02)
    near, far = np.full(N, 0.5, np.float32), np.full(N, 3.0, np.float32)
    e_near = np.std(np.concatenate([p.scan(0, near, A0, INC) - 0.5 for _ in range(20)]))
    e_far = np.std(np.concatenate([p.scan(0, far, A0, INC) - 3.0 for _ in range(20)]))
    assert e_near == pytest.approx(0.01, rel=0.15) and e_far == pytest.approx(0.06, rel=0.15)
    p = perturber(lidar_dropout=0.1)
    out = np.concatenate([p.scan(0, near, A0, INC) for _ in range(50)])
    lost = out != np.float32(0.5)
    assert lost.mean() == pytest.approx(0.1, abs=0.01)
    kinds = [np.isnan(out).sum(), np.isposinf(out).sum(), (out == 0).sum()]
    assert sum(kinds) == lost.sum() and min(kinds) > 0.25 * lost.sum()


def test_a_yaw_error_turns_the_scan_and_an_offset_moves_its_origin():
    ranges = np.full(N, np.inf, np.float32)
    ranges[180] = 2.0                                  # one return dead ahead (angle 0)
    p = perturber(lidar_yaw_error=math.radians(10))
    out = p.scan(0, ranges, A0, INC)
    assert np.flatnonzero(np.isfinite(out)).tolist() == [170]   # stated 10 deg to the right
    wall = np.where(np.abs(A0 + np.arange(N) * INC) < 0.5,
                    2.0 / np.cos(A0 + np.arange(N) * INC), np.inf).astype(np.float32)
    moved = offset_scan(wall, A0, INC, (0.1, 0.0), True)
    assert moved[180] == pytest.approx(1.9, abs=1e-3)  # 10 cm nearer the wall ahead
    assert np.isinf(moved[0])                           # nothing behind


def test_odometry_lags_and_drifts_in_heading_and_scale():
    p = perturber(odom_lag=2)
    seen = [p.odometry(0, (0.1 * k, 0.0, 0.0), (0.0, 0.0))[0][0] for k in range(5)]
    assert seen == pytest.approx([0.0, 0.0, 0.0, 0.1, 0.2])
    p = perturber(odom_drift_heading=0.05, odom_drift_scale=0.1)
    p.reset(0, (0.0, 0.0, 0.0))
    for k in range(1, 101):                            # 1 m straight ahead in 1 cm steps
        pose, _ = p.odometry(0, (0.01 * k, 0.0, 0.0), (0.1, 0.0))
    assert pose[2] == pytest.approx(0.05)               # 0.05 rad/m over 1 m
    assert math.hypot(pose[0], pose[1]) == pytest.approx(1.1, abs=1e-3)
    assert pose[1] > 0.02                               # the heading error bent the path
    back, _ = p.odometry(0, (0.9, 0.0, 0.0), (-0.1, 0.0))   # reversing 10 cm
    assert math.hypot(back[0] - pose[0], back[1] - pose[1]) == pytest.approx(0.11, abs=1e-3)


def test_domain_randomisation_draws_each_episodes_levels_within_the_values():
    cfg = PerturbationConfig(lidar_dropout=0.05, lidar_yaw_error=0.035, command_latency=1,
                             acceleration_limit=1.0, wheel_slip=0.1, period_jitter=0.1,
                             randomise_perturbations=True)
    rng = np.random.default_rng(0)
    draws = [cfg.drawn(rng) for _ in range(400)]
    dropout = np.array([d.lidar_dropout for d in draws])
    yaw = np.array([d.lidar_yaw_error for d in draws])
    assert 0 <= dropout.min() < 0.01 and 0.04 < dropout.max() <= 0.05
    assert -0.035 <= yaw.min() < -0.03 and 0.03 < yaw.max() <= 0.035     # either sign
    assert {d.command_latency for d in draws} == {0, 1}
    assert min(d.acceleration_limit for d in draws) >= 1.0
    assert np.median([d.acceleration_limit for d in draws]) == pytest.approx(2.0, rel=0.3)
    assert all(d.period_jitter == 0.1 and d.odom_lag == 0 and d.odom_drift_heading == 0
               for d in draws)                       # drawn every step / not set: unchanged
    # each robot's reset draws its own episode's levels; the commands obey them
    p = Perturber(cfg, 2, 0.1, np.random.default_rng(1))
    latencies = set()
    for episode in range(20):
        for i in range(2):
            p.reset(i, (0.0, 0.0, 0.0))
        assert p.levels[0] != p.levels[1]
        first = p.commands([[0.4, 0.0], [0.4, 0.0]])[:, 0]
        for i in range(2):
            assert (first[i] == 0.0) == (p.levels[i].command_latency == 1)
            latencies.add(p.levels[i].command_latency)
    assert latencies == {0, 1}
    fixed = Perturber(dataclasses.replace(cfg, randomise_perturbations=False), 1, 0.1,
                      np.random.default_rng(1))
    fixed.reset(0, (0.0, 0.0, 0.0))
    assert fixed.levels[0].command_latency == 1 and fixed.levels[0].lidar_dropout == 0.05
