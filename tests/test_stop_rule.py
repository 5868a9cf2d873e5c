"""The demo's early-stop rule (rl_nav_tools.run.stop_rule), a pure core."""

import pytest

from rl_nav_tools.run.stop_rule import StopRule


def test_one_window_is_the_old_rule():
    rule = StopRule(0.95, 0.03, window=100, windows=1)
    assert not rule.update(99, 1.0, 0.0)              # not a full window yet
    assert not rule.update(150, 0.94, 0.0)
    assert not rule.update(160, 0.97, 0.04)           # too many collisions
    assert rule.update(170, 0.95, 0.03)


def test_two_windows_need_the_target_a_window_apart():
    rule = StopRule(0.95, 0.03, window=100, windows=2)
    assert not rule.update(100, 0.90, 0.05)
    assert not rule.update(150, 0.96, 0.01)    # holds, but no earlier window to agree
    assert not rule.update(220, 0.97, 0.01)    # the check 100 episodes back (100) missed
    assert not rule.update(240, 0.93, 0.02)    # a dip
    assert rule.update(250, 0.96, 0.02)        # holds, and held at 150 (a disjoint window)
    rule = StopRule(0.95, 0.03, window=100, windows=2)
    for episodes in (100, 130, 160, 190):
        assert not rule.update(episodes, 0.99, 0.0)
    assert rule.update(200, 0.99, 0.0)         # 100 held too: 200 episodes in two windows


def test_three_windows():
    rule = StopRule(0.9, 0.1, window=10, windows=3)
    assert [rule.update(e, 1.0, 0.0) for e in (10, 15, 20, 25, 30)] == \
        [False, False, False, False, True]


def test_bad_windows_are_refused():
    with pytest.raises(ValueError, match='at least 1'):
        StopRule(0.95, 0.03, window=100, windows=0)
