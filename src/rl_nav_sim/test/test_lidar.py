"""Lidar against exact analytic distances and against pymunk's own ray queries."""

import math

import numpy as np
import pymunk
import pytest

from rl_nav_sim.physics.lidar import Lidar, LidarConfig
from rl_nav_sim.physics.simulator import Simulator
from rl_nav_sim.environment.world import Circle, World


def rectangle_ranges(x, y, theta, angles, sx, sy):
    """Distance along each beam from (x, y) to the inside of the room [0, sx] x [0, sy]."""
    out = []
    for a in angles + theta:
        dx, dy = math.cos(a), math.sin(a)
        ts = []
        if dx > 1e-12:
            ts.append((sx - x) / dx)
        if dx < -1e-12:
            ts.append(-x / dx)
        if dy > 1e-12:
            ts.append((sy - y) / dy)
        if dy < -1e-12:
            ts.append(-y / dy)
        out.append(min(ts))
    return np.array(out)


@pytest.mark.parametrize('pose', [(1.0, 1.0, 0.0), (3.3, 0.7, 2.1), (0.5, 1.5, -3.0)])
def test_room_ranges_match_analytic_distances(pose):
    cfg = LidarConfig(beams=360, range_min=0.0, range_max=100.0)
    world = World(name='room', size=(4.0, 2.0))
    ranges = Lidar(cfg).cast([pose[:2]], [pose[2]], world.segments())[0]
    expected = rectangle_ranges(*pose, cfg.beam_angles(), 4.0, 2.0)
    np.testing.assert_allclose(ranges, expected, rtol=0, atol=1e-9)


def test_cylinder_ranges_match_analytic_chord():
    cfg = LidarConfig(beams=720, range_min=0.0, range_max=100.0)
    d, r = 2.0, 0.5
    world = World(name='c', size=(10.0, 10.0), enclosed=False,
                  obstacles=[Circle((5.0 + d, 5.0), r)])
    ranges = Lidar(cfg).cast([(5.0, 5.0)], [0.0], circles=world.circles())[0]
    angles = cfg.beam_angles()
    half = math.asin(r / d)
    inside = np.abs(angles) < half - 1e-6
    expected = d * np.cos(angles[inside]) - np.sqrt(r ** 2 - (d * np.sin(angles[inside])) ** 2)
    np.testing.assert_allclose(ranges[inside], expected, atol=1e-9)
    assert np.all(np.isinf(ranges[np.abs(angles) > half + 1e-6]))
    assert ranges[np.argmin(np.abs(angles))] == pytest.approx(d - r)


@pytest.mark.parametrize('fov,beams', [(2 * math.pi, 360), (math.radians(270), 271),
                                       (math.radians(90), 45)])
def test_matches_pymunk_segment_queries_in_a_cluttered_world(fov, beams):
    cfg = LidarConfig(beams=beams, fov=fov, range_min=0.0, range_max=6.0)
    sim = Simulator('warehouse', lidar=cfg)
    arena = sim.arenas[0]
    checked = 0
    for seed in range(25):
        sim.reset(0, seed=seed)
        x, y, th = arena.poses()[0]
        ours = sim.observe().scans[0]
        own = pymunk.ShapeFilter(group=1)
        for k, a in enumerate(cfg.beam_angles()):
            end = (x + 6.0 * math.cos(a + th), y + 6.0 * math.sin(a + th))
            hit = arena.space.segment_query_first((x, y), end, 0.0, own)
            if hit is None:
                assert math.isinf(ours[k]), (seed, k, ours[k])
            else:
                assert ours[k] == pytest.approx(hit.alpha * 6.0, abs=1e-7), (seed, k)
                checked += 1
    assert checked > 1000


def test_rep117_out_of_range_and_too_close():
    cfg = LidarConfig(beams=4, range_min=0.5, range_max=3.0)
    world = World(name='r', size=(10.0, 10.0))
    ranges = Lidar(cfg).cast([(0.3, 5.0)], [0.0], world.segments())[0]
    # beams: -pi (wall 0.3 m away: too close), -pi/2 (5 m: nothing in range), 0, pi/2
    assert ranges[0] == -np.inf
    assert ranges[1] == np.inf and ranges[2] == np.inf and ranges[3] == np.inf


def test_partial_fov_geometry():
    cfg = LidarConfig(beams=181, fov=math.pi)
    assert cfg.angle_min == pytest.approx(-math.pi / 2)
    assert cfg.angle_max == pytest.approx(math.pi / 2)
    assert cfg.angle_increment == pytest.approx(math.pi / 180)
    full = LidarConfig(beams=360)
    assert full.angle_min == pytest.approx(-math.pi)
    assert full.angle_max == pytest.approx(math.pi - 2 * math.pi / 360)


def test_noise_is_gaussian_with_the_configured_std():
    cfg = LidarConfig(beams=3600, range_max=10.0, range_min=0.0, noise_std=0.02)
    world = World(name='r', size=(4.0, 4.0))
    lidar = Lidar(cfg, np.random.default_rng(5))
    clean = Lidar(LidarConfig(beams=3600, range_max=10.0, range_min=0.0))
    err = (lidar.cast([(2.0, 2.0)], [0.0], world.segments())
           - clean.cast([(2.0, 2.0)], [0.0], world.segments()))
    assert abs(err.mean()) < 0.002
    assert err.std() == pytest.approx(0.02, rel=0.1)


def test_many_sensors_in_separate_arenas_do_not_see_each_others_walls():
    cfg = LidarConfig(beams=8, range_min=0.0, range_max=100.0)
    small = World(name='s', size=(2.0, 2.0)).segments()
    big = World(name='b', size=(20.0, 20.0)).segments()
    segs = np.vstack([small, big])
    owner = np.r_[np.zeros(len(small)), np.ones(len(big))]
    ranges = Lidar(cfg).cast([(1.0, 1.0), (1.0, 1.0)], [0.0, 0.0], segs, owner,
                             sensor_owner=np.array([0, 1]))
    assert ranges[0, 4] == pytest.approx(1.0)      # beam 0 rad: small room's wall
    assert ranges[1, 4] == pytest.approx(19.0)     # big room's wall


@pytest.mark.parametrize('bad', [dict(beams=0), dict(fov=0.0), dict(fov=7.0),
                                 dict(range_min=2.0, range_max=1.0), dict(noise_std=-1.0)])
def test_invalid_config_is_refused(bad):
    with pytest.raises(ValueError):
        LidarConfig(**bad)
