"""The conformance checks fail on broken messages (and pass on good ones)."""

import math
from types import SimpleNamespace as NS

import numpy as np
import pytest
from contract_checks import (flat_surface_ahead, odom_problems, rotation_shift,
                             scan_problems, sector_min, stamp_problems)


def scan(ranges, angle_min=-math.pi, inc=None, range_min=0.1, range_max=5.0, frame='laser',
         angle_max=None, intensities=(), scan_time=0.1):
    n = len(ranges)
    inc = 2 * math.pi / n if inc is None else inc
    return NS(header=NS(frame_id=frame), ranges=list(ranges), angle_min=angle_min,
              angle_increment=inc,
              angle_max=angle_min + (n - 1) * inc if angle_max is None else angle_max,
              range_min=range_min, range_max=range_max, intensities=list(intensities),
              scan_time=scan_time, time_increment=0.0)


def odom(q=(0.0, 0.0, 0.0, 1.0), frame='odom', child='base_link', x=1.0):
    return NS(header=NS(frame_id=frame), child_frame_id=child,
              pose=NS(pose=NS(position=NS(x=x, y=2.0, z=0.0),
                              orientation=NS(x=q[0], y=q[1], z=q[2], w=q[3]))),
              twist=NS(twist=NS(linear=NS(x=0.1), angular=NS(z=0.0))))


def test_a_good_scan_passes():
    assert scan_problems(scan([1.0, math.inf, -math.inf, math.nan, 5.0, 0.1])) == []


@pytest.mark.parametrize('broken, expected', [
    (dict(ranges=[1.0, 7.0, 1.0]), 'outside'),
    (dict(ranges=[1.0, 0.01, 1.0]), 'outside'),
    (dict(ranges=[1.0] * 4, angle_max=-1.0), 'angle_max'),
    (dict(ranges=[1.0] * 4, inc=-0.1), 'angle_increment'),
    (dict(ranges=[1.0] * 4, range_min=3.0, range_max=2.0), 'range_min < range_max'),
    (dict(ranges=[1.0] * 4, frame=''), 'frame_id'),
    (dict(ranges=[1.0] * 4, intensities=[1.0]), 'intensities'),
    (dict(ranges=[math.nan] * 4), 'NaN'),
    (dict(ranges=[1.0]), 'at least 2'),
])
def test_broken_scans_are_named(broken, expected):
    problems = scan_problems(scan(**broken))
    assert problems and expected in ' '.join(problems)


def test_odometry_checks():
    assert odom_problems(odom()) == []
    s = math.sin(0.3)
    assert 'norm' in ' '.join(odom_problems(odom(q=(0, 0, s, 0.5))))
    assert 'roll or pitch' in ' '.join(odom_problems(odom(q=(s, 0, 0, math.cos(0.3)))))
    assert 'child_frame_id' in ' '.join(odom_problems(odom(child='')))
    assert 'non-finite' in ' '.join(odom_problems(odom(x=math.nan)))


def test_stamp_checks():
    steps = [100, 200, 300, 400, 500]
    assert stamp_problems(steps, steps) == []
    assert 'no odometry with the same stamp' in ' '.join(
        stamp_problems(steps, [s + 1 for s in steps]))
    assert 'do not increase' in ' '.join(stamp_problems([100, 300, 200, 400, 500], steps))


def test_rotation_shift_finds_the_turn_and_its_direction():
    rng = np.random.default_rng(0)
    before = rng.uniform(0.5, 4.0, 360)
    after = np.roll(before, -10)          # after[j] = before[j + 10]: turned +10 beams CCW
    k, err = rotation_shift(scan(before), scan(after), 20)
    assert k == 10 and err == 0.0
    k, _ = rotation_shift(scan(before), scan(np.roll(before, 10)), 20)
    assert k == -10


def test_flat_surface_and_sectors():
    angles = -math.pi + np.arange(360) * (2 * math.pi / 360)
    with np.errstate(divide='ignore'):
        wall = np.where(np.cos(angles) > 0.2, 1.5 / np.cos(angles), np.inf)
    d, normal, rms = flat_surface_ahead(scan(wall, range_max=10.0), 0.4)
    assert d == pytest.approx(1.5) and abs(normal) < 1e-6 and rms < 1e-9
    bumpy = wall.copy()
    bumpy[178:183] = 0.9                  # a post in front of the wall
    assert flat_surface_ahead(scan(bumpy, range_max=10.0), 0.4)[2] > 0.05
    assert sector_min(scan(bumpy, range_max=10.0), 0.0, 0.1) == pytest.approx(0.9)
    assert flat_surface_ahead(scan(np.full(360, np.inf)), 0.4) is None
