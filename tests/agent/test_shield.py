"""The safety shield (core/shield.py): it cuts forward speed only where the scan shows the
robot could not stop in time, never turns, and keeps a full-speed robot off the walls."""

import math

import numpy as np
import pytest

from rl_nav_agent.core import outcomes
from rl_nav_agent.core.shield import arc, scan_points, shield_command, stopping_distance
from rl_nav_agent.core.task import TaskConfig, shielded_command
from rl_nav_common.episodes import eval_seeds
from rl_nav_tools.learning.nav_task import NavTask

RADIUS, DECEL, REACT = 0.2, 2.5, 0.1


def wall(x0: float, y0: float, x1: float, y1: float, n: int = 200) -> np.ndarray:
    t = np.linspace(0.0, 1.0, n)[:, None]
    return np.array([x0, y0]) * (1 - t) + np.array([x1, y1]) * t


def shield(v, w, points):
    return shield_command(v, w, points, RADIUS, DECEL, REACT)


def test_scan_points_follow_rep117_and_drop_what_cannot_matter():
    ranges = [0.5, math.inf, -math.inf, math.nan, 0.05, 2.0, 0.3]
    pts = scan_points(ranges, 0.0, math.pi / 2, 0.1, 3.5)
    # 0.5 at 0 rad; -inf -> range_min at pi; 0.3 at 3 pi; the rest dropped:
    # +inf (no return), NaN (invalid), 0.05 (< range_min), 2.0 (beyond the 1 m that matters)
    assert pts == pytest.approx(np.array([[0.5, 0.0], [-0.1, 0.0], [-0.3, 0.0]]), abs=1e-9)


def test_stopping_distance_and_arcs():
    assert stopping_distance(0.5, 2.5, 0.1) == pytest.approx(0.05 + 0.05)
    straight = arc(0.5, 0.0, 0.1)
    assert straight[-1] == pytest.approx([0.1, 0.0])
    left = arc(0.5, 2.0, 0.1)                       # radius 0.25 m, turning left
    assert left[-1, 1] > 0 and np.all(np.hypot(left[:, 0], left[:, 1] - 0.25) ==
                                      pytest.approx(0.25))


def test_free_space_and_walls_alongside_keep_the_command():
    assert shield(0.5, 0.3, np.zeros((0, 2))) == (0.5, 0.3)
    corridor = np.concatenate([wall(-1, 0.25, 1, 0.25), wall(-1, -0.25, 1, -0.25)])
    assert shield(0.5, 0.0, corridor) == (0.5, 0.0)


def test_a_wall_ahead_cuts_forward_speed_to_what_stops_in_time():
    ahead = wall(0.25, -1, 0.25, 1)               # 5 cm of travel left before 0.2 m
    v, w = shield(0.5, 0.4, ahead)
    assert w == 0.4                                 # turning is never limited
    assert 0 < v < 0.5
    assert stopping_distance(v, DECEL, REACT) <= 0.05 + 1e-9
    assert shield(0.5, 0.0, wall(0.6, -1, 0.6, 1)) == (0.5, 0.0)   # 0.4 m left: no cut


def test_nothing_forward_when_already_too_close_ahead_but_free_to_move_away():
    assert shield(0.5, 0.0, np.array([[0.19, 0.0]])) == (0.0, 0.0)
    assert shield(0.5, 0.0, np.array([[-0.19, 0.0]])) == (0.5, 0.0)   # behind: moving off
    assert shield(0.5, 0.0, np.array([[0.0, 0.19]])) == (0.5, 0.0)    # beside: distance grows
    assert shield(-0.2, 0.0, np.array([[0.19, 0.0]])) == (-0.2, 0.0)  # reversing: untouched


def test_turning_into_an_obstacle_is_cut_turning_away_is_not():
    post = np.array([[0.15, 0.2]])                  # ahead and to the left
    assert shield(0.5, -2.0, post) == (0.5, -2.0)   # turning right, away from it
    assert shield(0.5, 2.0, post)[0] < 0.5


def test_off_by_default_and_shielded_command_uses_the_task_mapping():
    ahead = wall(0.25, -1, 0.25, 1)
    assert shielded_command(TaskConfig(), [1.0, 0.0], ahead) == (0.5, 0.0)
    v, w = shielded_command(TaskConfig(shield_radius=RADIUS), [1.0, 0.5], ahead)
    assert 0.0 <= v < 0.5 and w == 1.0


@pytest.mark.parametrize('kwargs', [{'shield_radius': -0.1}, {'shield_radius': math.nan},
                                    {'shield_deceleration': 0.0},
                                    {'shield_reaction_time': -1.0}])
def test_bad_shield_settings_are_refused(kwargs):
    with pytest.raises(ValueError, match='shield_'):
        TaskConfig(**kwargs)


def full_speed_ahead(task_cfg: TaskConfig, episodes: int = 12) -> dict:
    env = NavTask(seed=3, task_cfg=task_cfg)
    counts = {outcomes.GOAL: 0, outcomes.COLLISION: 0, outcomes.TIMEOUT: 0}
    for seed in eval_seeds(episodes):
        env.reset(seed)
        done, outcome = False, None
        while not done:
            _, _, term, trunc, outcome = env.step([1.0, 0.0])
            done = term or trunc
        counts[outcome] += 1
    return counts


def test_a_robot_driving_blindly_ahead_hits_walls_unshielded_and_never_shielded():
    """The physics simulator, its contact signal and its lidar: the shield's promise holds
    against the real thing, not only against hand-made points."""
    bare = full_speed_ahead(TaskConfig())
    safe = full_speed_ahead(TaskConfig(shield_radius=0.2))
    assert bare[outcomes.COLLISION] >= 8, bare
    assert safe[outcomes.COLLISION] == 0, safe
