"""Passages (core/passages.py): per sector, how far the robot's disc could drive straight.
They open the gaps min-pooled sectors close, close the ones the disc does not fit, and
ride at the end of the observation only when the layout asks for them."""

import math

import numpy as np
import pytest

from rl_nav_agent.core.episode import Episode
from rl_nav_agent.core.observation import (ObservationConfig, build_observation,
                                           parse_layout, scan_sectors)
from rl_nav_agent.core.passages import grid_travel, headings, passage_sectors, passage_travel
from rl_nav_agent.core.shield import scan_points
from rl_nav_agent.core.task import TaskConfig

BEAMS = 720
INC = 2 * math.pi / BEAMS
AMIN = -math.pi


def wall_with_gap(x: float, half_gap: float) -> np.ndarray:
    """Ranges of a full-circle scan at the origin facing a wall at x m, open for
    |y| < half_gap; nothing else in range."""
    ranges = np.full(BEAMS, np.inf)
    for k in range(BEAMS):
        a = AMIN + k * INC
        if math.cos(a) > 1e-6:
            y = x * math.tan(a)
            if abs(y) >= half_gap:
                ranges[k] = x / math.cos(a)
    return ranges


def passages(ranges, radius=0.2, sectors=20, fov=1.5 * math.pi, max_range=3.5):
    return passage_sectors(ranges, AMIN, INC, 0.05, 20.0, sectors, fov, max_range,
                           radius) * max_range


def test_headings_split_each_sector_at_a_degree_or_finer():
    h = headings(20, 1.5 * math.pi)
    assert h.shape == (20, 14)                       # 13.5 degrees a sector -> 14 headings
    assert h.min() > -0.75 * math.pi and h.max() < 0.75 * math.pi
    assert np.all(np.diff(h.reshape(-1)) > 0)
    assert np.diff(h.reshape(-1)).max() <= math.radians(1.0) + 1e-12
    assert headings(4, 0.01).shape == (4, 1)


def all_pairs(points, angles, radius, limit):
    """The definition, every point against every heading: the reference grid_travel must
    match."""
    c, s = np.cos(angles)[:, None], np.sin(angles)[:, None]
    along = points[None, :, 0] * c + points[None, :, 1] * s
    across = points[None, :, 1] * c - points[None, :, 0] * s
    reach = radius * radius - across * across
    at = np.where((reach > 0) & (along > 0), along - np.sqrt(np.maximum(reach, 0)), np.inf)
    return np.clip(at.min(axis=1, initial=np.inf), 0.0, limit)


def test_free_travel_is_the_distance_to_first_contact_of_the_disc():
    points = np.array([[2.0, 0.1], [-0.1, 0.0], [0.1, 0.5]])
    # straight ahead the disc (r 0.2) meets (2, 0.1) at 2 - sqrt(0.04 - 0.01), and to the
    # left it meets (0.1, 0.5) as soon; (-0.1, 0), inside the disc, blocks the heading
    # straight back at once and the others not at all (the disc moves away from it)
    got = grid_travel(points, 0.0, math.pi / 2, 3, 0.2, 3.5)
    assert got[0] == pytest.approx(2.0 - math.sqrt(0.03))
    assert got[1] == pytest.approx(0.5 - math.sqrt(0.03))
    assert got[2] == pytest.approx(0.0)
    assert grid_travel(points[:1], math.pi, 1.0, 1, 0.2, 3.5) == pytest.approx(3.5)
    assert np.all(grid_travel(np.empty((0, 2)), 0.0, 0.1, 5, 0.2, 3.5) == 3.5)


@pytest.mark.parametrize('fov,sectors', [(1.5 * math.pi, 20), (2 * math.pi, 7), (math.pi, 40)])
def test_point_by_point_matches_every_pair(fov, sectors):
    rng = np.random.default_rng(sectors)
    angles = headings(sectors, fov).reshape(-1)
    for _ in range(100):
        n = int(rng.integers(1, 400))
        ranges = rng.uniform(0.05, 5.0, n)
        ranges[rng.random(n) < 0.2] = math.inf
        points = scan_points(ranges, -math.pi + rng.uniform(-0.1, 0.1), 2 * math.pi / n,
                             0.05, 20.0, reach=3.7)
        fast = grid_travel(points, float(angles[0]), fov / angles.size, angles.size, 0.2, 3.5)
        np.testing.assert_allclose(fast, all_pairs(points, angles, 0.2, 3.5), atol=1e-9)


@pytest.mark.parametrize('full_circle', [True, False])
def test_the_scan_path_matches_every_pair_near_and_far(full_circle):
    """passage_travel (the far points through the cached band, the near ones against
    every heading) against the definition on the scan's points, REP-117 readings and
    points inside the disc included."""
    rng = np.random.default_rng(7 + full_circle)
    for trial in range(300):
        n = int(rng.integers(0, 500))
        inc = (2 * math.pi if full_circle else rng.uniform(1.0, 5.0)) / max(n, 1)
        amin = (-math.pi + rng.uniform(-0.2, 0.2)) if full_circle else -inc * n / 2
        ranges = rng.uniform(0.0, 5.0, n) * (0.15 if rng.random() < 0.3 else 1.0)
        if trial % 2:                   # a few returns, each one deciding its headings
            ranges[rng.random(n) < 0.97] = math.inf
            ranges = np.where(rng.random(n) < 0.5, ranges * 0.15, ranges)
        for bad, share in ((math.inf, 0.1), (math.nan, 0.05), (-math.inf, 0.02)):
            ranges[rng.random(n) < share] = bad
        range_max, radius = float(rng.choice([20.0, 3.5, 2.0, 0.0])), float(rng.uniform(0.1, 0.3))
        sectors, fov = int(rng.integers(1, 40)), float(rng.uniform(0.5, 2 * math.pi))
        angles = headings(sectors, fov).reshape(-1)
        step = fov / angles.size
        got = passage_travel(ranges, amin, inc, 0.05, range_max, float(angles[0]), step,
                             angles.size, radius, 3.5)
        points = scan_points(ranges, amin, inc, 0.05, range_max, reach=3.5 + radius)
        np.testing.assert_allclose(got, all_pairs(points, angles, radius, 3.5), atol=1e-9)


def test_a_gap_the_disc_fits_reads_open_where_min_pooling_closes_it():
    ranges = wall_with_gap(2.0, 0.3)                # 0.6 m wide, 2 m ahead
    cfg = ObservationConfig()                       # 20 sectors over the front 270 deg
    pooled = scan_sectors(ranges, AMIN, INC, 0.05, 20.0, cfg) * cfg.max_range
    opened = passages(ranges)
    ahead = [9, 10]                                 # the two sectors either side of 0
    assert np.all(pooled[ahead] < 2.1)              # the pooled sectors see the wall
    assert np.all(opened[ahead] == pytest.approx(3.5))   # the disc drives through
    assert np.all(opened[:5] == pytest.approx(3.5))    # the wall is out of reach there
    assert np.all(opened[6:9] < 3.1)                # toward the wall beside the gap: shut


def test_a_gap_narrower_than_the_disc_stays_closed():
    opened = passages(wall_with_gap(2.0, 0.15))     # 0.3 m wide, the disc 0.4 m
    assert np.all(opened[[9, 10]] < 2.0)
    wider = passages(wall_with_gap(2.0, 0.15), radius=0.1)
    assert np.all(wider[[9, 10]] == pytest.approx(3.5))


def test_rep117_readings_and_an_empty_scan():
    ranges = np.full(BEAMS, np.nan)                 # all invalid: nothing seen
    assert np.all(passages(ranges) == pytest.approx(3.5))
    ranges[BEAMS // 2] = -math.inf                  # too close to measure, dead ahead
    blocked = passages(ranges)
    assert blocked[9] == pytest.approx(0.0) or blocked[10] == pytest.approx(0.0)
    assert np.all(passages([]) == pytest.approx(3.5))


def test_the_observation_appends_passages_only_with_the_layout():
    cfg = ObservationConfig(sectors=20, passage_radius=0.2)
    assert cfg.dim == ObservationConfig(passage_radius=0).dim + 20
    assert cfg.layout.endswith('w0.2') and parse_layout(cfg.layout).passage_radius == 0.2
    episode = Episode(cfg, TaskConfig())
    episode.start(1, (5.0, 0.0), 0)
    scan = {'ranges': wall_with_gap(2.0, 0.3), 'angle_min': AMIN, 'angle_increment': INC,
            'range_min': 0.05, 'range_max': 20.0}
    obs, _ = episode.observe(scan, (0.0, 0.0, 0.0), 0)
    assert obs.shape == (cfg.dim,)
    np.testing.assert_allclose(obs[-20:], passages(scan['ranges']) / 3.5, atol=1e-6)
    sectors = obs[:20]
    with pytest.raises(ValueError, match='passage'):
        build_observation(sectors, (0, 0, 0), (1, 0), (0, 0), cfg)          # missing
    with pytest.raises(ValueError, match='passage'):
        build_observation(sectors, (0, 0, 0), (1, 0), (0, 0),
                          ObservationConfig(passage_radius=0),
                          passages=np.ones(20))                               # unasked
    for bad in (-0.1, math.nan, math.inf):
        with pytest.raises(ValueError, match='passage_radius'):
            ObservationConfig(passage_radius=bad)
