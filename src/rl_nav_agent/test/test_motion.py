"""core/motion.py: closing speeds per sector from two scans and the odometry between them."""

import math

import numpy as np
import pytest

from rl_nav_agent.core.episode import MOTION_STEPS, Episode
from rl_nav_agent.core.motion import closing_speeds, lateral_speeds, objects, surface_ranges
from rl_nav_agent.core.observation import ObservationConfig, build_observation, parse_layout
from rl_nav_agent.core.task import TaskConfig

BEAMS, FOV, SECTORS, MAX_RANGE = 360, 1.5 * math.pi, 20, 3.5
ROOM = [((-4, -3), (5, -3)), ((5, -3), (5, 3)), ((5, 3), (-4, 3)), ((-4, 3), (-4, -3)),
        ((1.5, 0.4), (2.1, 0.4)), ((2.1, 0.4), (2.1, 1.2)), ((2.1, 1.2), (1.5, 1.2)),
        ((1.5, 1.2), (1.5, 0.4))]                      # a room with a box ahead-left


def scan_of(pose, segments=ROOM, discs=()):
    """A 360-beam full-circle LaserScan (as a dict) taken at pose (x, y, yaw)."""
    angles = -math.pi + np.arange(BEAMS) * (2 * math.pi / BEAMS)
    d = np.stack([np.cos(angles + pose[2]), np.sin(angles + pose[2])], axis=1)
    o = np.array(pose[:2], float)
    best = np.full(BEAMS, np.inf)
    for a, b in segments:
        a, b = np.array(a, float), np.array(b, float)
        e = b - a
        den = d[:, 0] * e[1] - d[:, 1] * e[0]
        with np.errstate(divide='ignore', invalid='ignore'):
            t = ((a[0] - o[0]) * e[1] - (a[1] - o[1]) * e[0]) / den
            q = ((a[0] - o[0]) * d[:, 1] - (a[1] - o[1]) * d[:, 0]) / den
        hit = (np.abs(den) > 1e-12) & (t > 0) & (q >= 0) & (q <= 1)
        best = np.where(hit, np.minimum(best, t), best)
    for (cx, cy), radius in discs:
        f = o - (cx, cy)
        bq = d @ f
        disc = bq * bq - (f @ f - radius * radius)
        t = -bq - np.sqrt(np.maximum(disc, 0.0))
        best = np.where((disc >= 0) & (t > 0), np.minimum(best, t), best)
    ranges = np.where(best <= MAX_RANGE, best, np.inf)
    return {'ranges': ranges, 'angle_min': -math.pi, 'angle_increment': 2 * math.pi / BEAMS,
            'range_min': 0.12, 'range_max': MAX_RANGE}


def speeds(before, after, discs_before=(), discs_after=(), dt=0.1, scale=0.5):
    return closing_speeds(scan_of(after, discs=discs_after), scan_of(before, discs=discs_before),
                          before, after, dt, SECTORS, FOV, MAX_RANGE, scale)


@pytest.mark.parametrize('after', [(0.05, 0.0, 0.0), (0.0, 0.0, 0.2), (0.04, 0.02, -0.2),
                                   (0.3, 0.2, 0.1)])
def test_a_still_world_reads_still_however_the_robot_moves(after):
    # driving at 0.5 m/s, turning at 2 rad/s, past the box's corners (which show new faces)
    out = speeds((0.0, 0.0, 0.0), after)
    assert np.abs(out).max() < 0.1                     # below 0.05 m/s in every sector


def test_range_noise_averages_out_over_a_surface():
    # 1 cm of Gaussian range noise (kinematic_sim's lidar) on both scans, 0.2 s apart (the
    # episode's baseline): about 0.07 m/s on each beam, a few times less over a surface
    rng = np.random.default_rng(3)
    before, after = scan_of((0.0, 0.0, 0.0)), scan_of((0.1, 0.0, 0.1))
    for scan in (before, after):
        scan['ranges'] = scan['ranges'] + rng.normal(0.0, 0.01, BEAMS)
    out = closing_speeds(after, before, (0.0, 0.0, 0.0), (0.1, 0.0, 0.1), 0.2, SECTORS, FOV,
                         MAX_RANGE, 0.5)
    assert np.abs(out).max() < 0.25 and np.abs(out).mean() < 0.08


def test_the_same_scans_compared_directly_would_read_motion():
    # what the surface matching is for: min-pooled sectors of the two scans, even with
    # the first moved by the odometry, differ by the beams' spacing on slanted walls
    from rl_nav_agent.core.observation import scan_sectors
    cfg = ObservationConfig(passage_radius=0)
    a, b = scan_of((0.0, 0.0, 0.0)), scan_of((0.05, 0.0, 0.0))
    raw = (scan_sectors(b['ranges'], -math.pi, b['angle_increment'], 0.12, 3.5, cfg)
           - scan_sectors(a['ranges'], -math.pi, a['angle_increment'], 0.12, 3.5, cfg))
    assert np.abs(raw).max() * MAX_RANGE / 0.1 > 0.2   # m/s of apparent motion


def test_a_disc_coming_closer_reads_its_speed_in_its_sector():
    disc_at = lambda x: [((x, 0.0), 0.25)]                      # noqa: E731
    out = speeds((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), disc_at(1.5), disc_at(1.46),
                 scale=1.0)                                     # 0.4 m/s toward the robot
    ahead = SECTORS // 2
    assert out[ahead] == pytest.approx(-0.4, abs=0.05)
    assert out[ahead - 1] == pytest.approx(-0.4, abs=0.05)     # it spans both middle ones
    others = np.delete(out, [ahead - 1, ahead])
    assert np.abs(others).max() < 0.05
    away = speeds((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), disc_at(1.46), disc_at(1.5), scale=1.0)
    assert away[ahead] == pytest.approx(0.4, abs=0.05)


def test_a_disc_coming_closer_while_the_robot_drives_and_turns():
    # the robot drives 5 cm and turns 0.1 rad; the disc comes 3 cm closer to where it was
    before, after = (0.0, 0.0, 0.0), (0.05, 0.0, 0.1)
    out = speeds(before, after, [((1.6, 0.0), 0.25)], [((1.57, 0.0), 0.25)], scale=1.0)
    assert out.min() == pytest.approx(-0.3, abs=0.06)
    assert np.abs(speeds(before, after, [((1.6, 0.0), 0.25)], [((1.6, 0.0), 0.25)],
                         scale=1.0)).max() < 0.05


def test_a_speed_is_divided_by_the_scale_and_clipped():
    disc_at = lambda x: [((x, 0.0), 0.25)]                      # noqa: E731
    fast = speeds((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), disc_at(1.5), disc_at(1.4), scale=0.5)
    assert fast.min() == -1.0                                   # 1 m/s against 0.5


def test_unknown_reads_zero():
    scan = scan_of((0.0, 0.0, 0.0))
    assert not closing_speeds(scan, scan, (0, 0, 0), (0.05, 0, 0), 0.0, SECTORS, FOV,
                              MAX_RANGE, 0.5).any()                      # no time between
    nothing = {**scan, 'ranges': np.full(BEAMS, np.inf)}
    assert not closing_speeds(scan, nothing, (0, 0, 0), (0, 0, 0), 0.1, SECTORS, FOV,
                              MAX_RANGE, 0.5).any()                      # nothing seen before
    nan = {**scan, 'ranges': np.full(BEAMS, np.nan)}
    assert not closing_speeds(nan, scan, (0, 0, 0), (0, 0, 0), 0.1, SECTORS, FOV,
                              MAX_RANGE, 0.5).any()
    for n in (0, 1, 2, 4):                              # too few beams to tell
        few = {**scan, 'ranges': np.ones(n)}
        assert not closing_speeds(few, scan, (0, 0, 0), (0, 0, 0), 0.1, SECTORS, FOV,
                                  MAX_RANGE, 0.5).any()
        assert not closing_speeds(scan, few, (0, 0, 0), (0, 0, 0), 0.1, SECTORS, FOV,
                                  MAX_RANGE, 0.5).any()


def test_the_previous_surface_seen_from_where_the_robot_is_now():
    scan = scan_of((0.0, 0.0, 0.0))
    moved = surface_ranges(scan['ranges'], -math.pi, scan['angle_increment'], 0.12, 3.5,
                           (0.0, 0.0, 0.0), (0.2, 0.1, 0.3), BEAMS, -math.pi,
                           scan['angle_increment'])
    truth = scan_of((0.2, 0.1, 0.3))['ranges']
    both = np.isfinite(moved) & np.isfinite(truth)
    assert both.sum() > 100
    assert np.median(np.abs(moved[both] - truth[both])) < 1e-6   # the same surface ...
    assert np.quantile(np.abs(moved[both] - truth[both]), 0.95) < 0.02


def test_layout_and_episode():
    cfg = ObservationConfig(sectors=SECTORS, motion_scale=0.5)
    assert cfg.dim == ObservationConfig(sectors=SECTORS).dim + 2 * SECTORS
    assert 'm0.5l' in cfg.layout and parse_layout(cfg.layout).motion_scale == 0.5
    with pytest.raises(ValueError, match='closing speeds without lateral speeds'):
        parse_layout(cfg.layout.replace('m0.5l', 'm0.5'))     # the layout before them
    assert 'm' not in ObservationConfig().layout.split('t0')[1]
    with pytest.raises(ValueError, match='motion_scale'):
        ObservationConfig(motion_scale=-1.0)
    with pytest.raises(ValueError, match='closing speeds'):
        build_observation(np.ones(SECTORS), (0, 0, 0), (1, 0), (0, 0),
                          ObservationConfig(sectors=SECTORS, motion_scale=0.5,
                                            passage_radius=0))
    with pytest.raises(ValueError, match='cannot reshape'):          # closing speeds only
        build_observation(np.ones(SECTORS), (0, 0, 0), (1, 0), (0, 0),
                          ObservationConfig(sectors=SECTORS, motion_scale=0.5,
                                            passage_radius=0), motion=np.zeros(SECTORS))
    episode = Episode(ObservationConfig(sectors=SECTORS, motion_scale=0.5, passage_radius=0),
                      TaskConfig())
    at = slice(SECTORS + 5, 2 * SECTORS + 5)
    for ep in (1, 2):
        episode.start(ep, (3.0, 0.0), 0)
        xs = (1.5, 1.5, 1.45, 1.45)             # the disc comes 5 cm closer in step 2 only
        seen = [episode.observe(scan_of((0, 0, 0), discs=[((x, 0.0), 0.25)]),
                                (0.0, 0.0, 0.0), t * 100_000_000)[0] for t, x in enumerate(xs)]
        assert not seen[0][at].any()                        # nothing to compare with yet
        assert np.abs(seen[1][at]).max() < 0.05             # still against the first
        # against the scan two steps back: 5 cm in 0.2 s, 0.25 m/s (/ 0.5), in both
        assert seen[2][at].min() == pytest.approx(-0.5, abs=0.05)
        assert seen[3][at].min() == pytest.approx(-0.5, abs=0.05)
    assert MOTION_STEPS == 2


def lateral(before, after, discs_before=(), discs_after=(), dt=0.2, scale=1.0):
    return lateral_speeds(scan_of(after, discs=discs_after), scan_of(before, discs=discs_before),
                          before, after, dt, SECTORS, FOV, scale)


def test_a_disc_crossing_ahead_reads_its_lateral_speed_and_the_walls_read_none():
    # 0.4 m/s to the robot's left, 1.5 m ahead: its range barely changes, its centre moves
    out = lateral((0, 0, 0), (0, 0, 0), [((1.5, -0.04), 0.2)], [((1.5, 0.04), 0.2)])
    ahead = [SECTORS // 2 - 1, SECTORS // 2]
    assert out[ahead] == pytest.approx([0.4, 0.4], abs=0.05)
    assert not np.delete(out, ahead).any()       # the walls and the still box read 0
    right = lateral((0, 0, 0), (0, 0, 0), [((1.5, 0.04), 0.2)], [((1.5, -0.04), 0.2)])
    assert right[ahead] == pytest.approx([-0.4, -0.4], abs=0.05)
    assert lateral((0, 0, 0), (0, 0, 0), [((1.5, 0.04), 0.2)], [((1.5, -0.04), 0.2)],
                   scale=0.2).min() == -1.0                          # / scale, clipped


@pytest.mark.parametrize('after', [(0.1, 0.0, 0.3), (0.05, 0.02, -0.2), (0.0, 0.0, 0.4)])
def test_still_objects_read_still_however_the_robot_moves(after):
    # a disc and the box seen from two poses: only the robot moved (odometry takes it out)
    discs = [((1.5, 0.5), 0.2), ((2.5, -1.0), 0.15)]
    assert np.abs(lateral((0, 0, 0), after, discs, discs)).max() < 0.12
    moving = lateral((0, 0, 0), after, discs, [((1.5, 0.42), 0.2), ((2.5, -1.0), 0.15)])
    assert moving.min() == pytest.approx(-0.4, abs=0.1)    # and one moving, the same way


def test_lateral_speeds_under_range_noise():
    # 1 cm of range noise (kinematic_sim's) on both scans: a centre averages its beams
    rng = np.random.default_rng(0)
    discs = [((1.5, 0.3), 0.2), ((2.5, -1.0), 0.15)]
    read = []
    for _ in range(300):
        a, b = scan_of((0.05, 0, 0.1), discs=discs), scan_of((0, 0, 0), discs=discs)
        a['ranges'] = a['ranges'] + rng.normal(0, 0.01, BEAMS)
        b['ranges'] = b['ranges'] + rng.normal(0, 0.01, BEAMS)
        read.append(lateral_speeds(a, b, (0, 0, 0), (0.05, 0, 0.1), 0.2, SECTORS, FOV, 1.0))
    read = np.abs(np.array(read))
    assert read.mean() < 0.03 and np.quantile(read, 0.999) < 0.12     # m/s, still objects


def test_objects_are_the_small_surfaces_and_unknown_reads_zero():
    centres, run, _ = objects(**{k: v for k, v in scan_of((0, 0, 0), discs=[((1.5, 0.0), 0.2)])
                              .items()}, pose_from=(0, 0, 0), pose_to=(0, 0, 0))
    # the disc and the box's faces, not the room's walls; the disc's centre behind its arc
    assert any(np.hypot(*(c - (1.5, 0.0))) < 0.05 for c in centres)
    assert (run >= 0).sum() < BEAMS // 4
    scan = scan_of((0, 0, 0), discs=[((1.5, 0.0), 0.2)])
    assert not lateral_speeds(scan, scan, (0, 0, 0), (0, 0, 0), 0.0, SECTORS, FOV, 1).any()
    nothing = {**scan, 'ranges': np.full(BEAMS, np.inf)}
    assert not lateral_speeds(scan, nothing, (0, 0, 0), (0, 0, 0), 0.2, SECTORS, FOV, 1).any()
    assert not lateral_speeds(nothing, scan, (0, 0, 0), (0, 0, 0), 0.2, SECTORS, FOV, 1).any()
    # 3 m/s: not found again; the box behind it, hidden in part now, is not followed
    far = lateral((0, 0, 0), (0, 0, 0), [((1.5, -0.3), 0.2)], [((1.5, 0.3), 0.2)])
    assert not far.any()


def test_lateral_speeds_in_the_episode():
    cfg = ObservationConfig(sectors=SECTORS, motion_scale=0.5, passage_radius=0)
    episode = Episode(cfg, TaskConfig())
    closing, across = slice(SECTORS + 5, 2 * SECTORS + 5), slice(2 * SECTORS + 5, None)
    episode.start(0, (3.0, 0.0), 0)
    ys = (0.0, 0.0, 0.04)                   # the disc moves 4 cm left in step 2 only
    seen = [episode.observe(scan_of((0, 0, 0), discs=[((1.5, y), 0.25)]), (0.0, 0.0, 0.0),
                            t * 100_000_000)[0] for t, y in enumerate(ys)]
    assert seen[0].size == cfg.dim and not seen[0][across].any()
    assert np.abs(seen[1][across]).max() < 0.05
    # against the scan two steps back: 4 cm in 0.2 s, 0.2 m/s (/ 0.5) to the left, to
    # within the beams' spacing (a beam more or less on a disc moves its centroid ~1 cm)
    assert seen[2][across].max() == pytest.approx(0.4, abs=0.15)
    assert np.abs(seen[2][closing]).max() < 0.2
