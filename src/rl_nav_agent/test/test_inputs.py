"""core/inputs.py: which scans and odometry make a step, which are skipped (and why), and
the per-kind throttle of the warnings (rl_nav_common/complaints.py)."""

import math

import pytest

from rl_nav_agent.core.inputs import map_problem, odom_problem, quaternion_note, scan_problem
from rl_nav_common.complaints import Complaints, kind_of

N = 360
INC = 2 * math.pi / N
GOOD = dict(angle_min=-math.pi, angle_max=-math.pi + INC * (N - 1), angle_increment=INC,
            range_min=0.12, range_max=3.5)


def check(ranges, n_intensities=0, **geometry):
    g = dict(GOOD, **geometry)
    return scan_problem(ranges, g['angle_min'], g['angle_max'], g['angle_increment'],
                        g['range_min'], g['range_max'], n_intensities)


def test_good_scans_pass_including_rep117_infinities():
    assert check([1.0] * N) == (None, None)
    assert check([math.inf] * N) == (None, None)                    # an empty room
    assert check([1.0] * (N - 1) + [math.nan]) == (None, None)      # one invalid beam
    off_by_one = dict(angle_max=-math.pi + INC * N)                 # a common driver habit
    assert check([1.0] * N, **off_by_one) == (None, None)
    kinematic = dict(angle_min=-2.356, angle_increment=4.712 / 215, angle_max=2.356)
    assert check([1.0] * 216, **kinematic) == (None, None)


@pytest.mark.parametrize('ranges,geometry,words', [
    ([], {}, 'no beams'),
    ([1.0] * 200_000, {'angle_increment': 2 * math.pi / 200_000}, 'more than'),
    ([1.0] * N, {'angle_increment': 0.0}, 'must be > 0'),
    ([1.0] * N, {'angle_increment': -INC}, 'must be > 0'),
    ([1.0] * N, {'angle_increment': math.nan}, 'non-finite'),
    ([1.0] * N, {'angle_max': 0.5}, 'does not fit'),
    ([1.0] * N, {'range_max': 0.0}, 'range_min'),
    ([math.nan] * N, {}, 'no usable reading'),
    ([1e30] * N, {}, 'no usable reading'),
    ([1.0] * (4 * N), {'angle_max': -math.pi + INC * (4 * N - 1)}, 'more than a full turn'),
])
def test_bad_scans_are_skipped_with_the_reason(ranges, geometry, words):
    problem, _ = check(ranges, **geometry)
    assert problem and words in problem


def test_notes_keep_the_scan():
    assert 'blocked' in check([-math.inf] * N)[1] and check([-math.inf] * N)[0] is None
    problem, note = check([1.0] * N, n_intensities=7)
    assert problem is None and '7 intensities for 360 beams' in note


def test_odometry():
    assert odom_problem((1.0, 2.0), (0, 0, 0, 1)) == (None, (0, 0, 0, 1))
    assert 'non-finite' in odom_problem((math.nan, 0.0), (0, 0, 0, 1))[0]
    assert 'non-finite' in odom_problem((0.0, 0.0), (math.nan, 0, 0, 1))[0]
    assert 'zero' in odom_problem((0.0, 0.0), (0, 0, 0, 0))[0]
    problem, unit = odom_problem((0.0, 0.0), (0, 0, 7.0, 0))
    assert problem is None and unit == pytest.approx((0, 0, 1.0, 0))
    assert 'norm 7.000' in quaternion_note((0, 0, 7.0, 0))
    assert quaternion_note((0, 0, 0, 1.0)) is None


def test_maps():
    assert map_problem(0.05, 4, 3, 12, (-1.0, 2.0)) is None
    assert 'resolution 0' in map_problem(0.0, 4, 3, 12, (0.0, 0.0))
    assert 'resolution nan' in map_problem(math.nan, 4, 3, 12, (0.0, 0.0))
    assert '11 cells for a 4 x 3 grid' in map_problem(0.05, 4, 3, 11, (0.0, 0.0))
    assert '0 cells for a 0 x 3 grid' in map_problem(0.05, 0, 3, 0, (0.0, 0.0))
    assert 'origin' in map_problem(0.05, 4, 3, 12, (math.inf, 0.0))


def test_complaints_throttle_per_kind_and_count_the_hidden_ones():
    now = [0.0]
    said = []

    class Logger:
        warning = said.append

        def error(self, text):
            raise AssertionError('a warning, not an error')
    c = Complaints(Logger(), period=5.0, clock=lambda: now[0])
    assert c.warn('a', 'first a')
    assert not c.warn('a', 'second a')                  # same kind, too soon
    assert c.warn('b', 'first b')                       # another kind is not hidden
    now[0] = 6.0
    assert c.warn('a', 'third a')
    assert said == ['first a', 'first b',
                    'third a (1 more like it since the last such warning)']
    assert c.count == 4


def test_complaints_of_two_severities_from_one_process_do_not_clash():
    """rclpy refuses a call site that logs at two severities (the fuzzer found the agent
    dying of it): each severity has its own line."""
    import rclpy.logging
    logger = rclpy.logging.get_logger('complaints_test')
    assert Complaints(logger).warn('a', 'a warning') is True
    assert Complaints(logger, error=True).warn('b', 'an error') is True
    assert Complaints(logger).warn('c', 'a warning again') is True

    clash = rclpy.logging.get_logger('complaints_clash')

    def one_call_site(level: str, text: str):      # what Complaints must not do
        getattr(clash, level)(text)
    one_call_site("warning", "first")
    with pytest.raises(ValueError):                # rclpy refuses the second severity
        one_call_site('error', 'second')


def test_kind_of_ignores_numbers_but_not_words():
    assert kind_of('odom', 'stamp 3.1 s is before') == kind_of('odom', 'stamp 47.0 s is before')
    assert kind_of('scan', 'no beams') != kind_of('scan', 'no usable reading')
