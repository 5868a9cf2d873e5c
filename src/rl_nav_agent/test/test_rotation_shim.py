"""core/rotation_shim.py: a plan's steering point far off the heading turns the robot in
place towards it until it lies within half the angle, a turn starting only in the clear;
the task's command, the episode's state and the agent's session carry it; off, or without
a plan, nothing changes."""

import math

import numpy as np
import pytest
from test_motion import scan_of

from rl_nav_agent.core.episode import Episode
from rl_nav_agent.core.observation import ObservationConfig
from rl_nav_agent.core.rotation_shim import (RELEASE, START_CLEARANCE, nearest_return,
                                             turn_direction)
from rl_nav_agent.core.task import TaskConfig, shielded_command

ANGLE = 1.57
BOX = [((-6, -6), (6, -6)), ((6, -6), (6, 6)), ((6, 6), (-6, 6)), ((-6, 6), (-6, -6))]


def at(bearing, pose=(1.0, 2.0, 0.5)):
    """A steering point 2 m from pose, `bearing` rad off its heading."""
    return (pose[0] + 2 * math.cos(pose[2] + bearing), pose[1] + 2 * math.sin(pose[2] + bearing))


def test_a_point_far_off_the_heading_starts_a_turn_towards_it():
    pose = (1.0, 2.0, 0.5)
    assert turn_direction(pose, at(2.0), ANGLE, 0) == 1           # to the left
    assert turn_direction(pose, at(-2.0), ANGLE, 0) == -1         # to the right
    assert turn_direction(pose, at(3.1), ANGLE, 0) == 1           # nearly behind
    assert turn_direction(pose, at(1.0), ANGLE, 0) == 0           # the policy drives
    assert turn_direction(pose, at(-1.0), ANGLE, 0) == 0
    # the heading's wrap: yaw near pi, the point just across it
    assert turn_direction((0.0, 0.0, 3.1), at(-0.1, (0.0, 0.0, 3.1)), ANGLE, 0) == 0


def test_a_turn_goes_on_until_the_point_is_within_half_the_angle():
    pose = (1.0, 2.0, 0.5)
    inside = RELEASE * ANGLE
    assert turn_direction(pose, at(inside + 0.1), ANGLE, 1) == 1     # not yet
    assert turn_direction(pose, at(inside - 0.1), ANGLE, 1) == 0     # done
    assert turn_direction(pose, at(inside + 0.1), ANGLE, 0) == 0     # none started there
    # a turn under way the wrong way round (the point swung across behind): the way it was
    assert turn_direction(pose, at(-2.5), ANGLE, 1) == 1


def test_a_turn_starts_only_in_the_clear_and_one_under_way_goes_on():
    pose = (1.0, 2.0, 0.5)
    near = START_CLEARANCE - 0.05
    assert turn_direction(pose, at(2.5), ANGLE, 0, near) == 0       # beside an obstacle
    assert turn_direction(pose, at(2.5), ANGLE, 0, START_CLEARANCE) == 1
    assert turn_direction(pose, at(1.2), ANGLE, 1, near) == 1        # under way: on
    scan = {'ranges': [np.nan, -np.inf, 0.01, np.inf, 2.0, 0.7], 'range_min': 0.1}
    assert nearest_return(scan) == 0.7                  # none, too near to be a reading, far
    assert nearest_return({'ranges': [np.inf, np.nan], 'range_min': 0.1}) == math.inf


def test_off_or_without_a_plan_nothing_turns():
    pose = (0.0, 0.0, 0.0)
    assert turn_direction(pose, at(3.0, pose), 0.0, 0) == 0
    assert turn_direction(pose, None, ANGLE, 1) == 0                 # the plan went stale


def test_the_task_turns_in_place_at_the_top_rate_and_the_episode_keeps_the_turn():
    cfg = TaskConfig(rotate_to_plan=ANGLE)
    ahead = np.array([1.0, 0.0], np.float32)
    assert shielded_command(cfg, ahead, None) == (cfg.max_linear_velocity, 0.0)
    assert shielded_command(cfg, ahead, None, turn=1) == (0.0, cfg.max_angular_velocity)
    assert shielded_command(cfg, ahead, None, turn=-1) == (0.0, -cfg.max_angular_velocity)
    episode = Episode(ObservationConfig(), cfg)
    episode.start(0, (5.0, 0.0), 0)
    scan = scan_of((0, 0, 0), BOX)
    episode.observe(scan, (0.0, 0.0, 0.0), 0, steer=(-2.0, 0.5))     # behind, to the left
    assert episode.turn == 1
    episode.observe(scan, (0.0, 0.0, 2.5), 100_000_000, steer=(-2.0, 0.5))
    assert episode.turn == 0                                          # faces it now
    episode.observe(scan, (0.0, 0.0, 0.0), 200_000_000, steer=None)   # steers to the goal
    assert episode.turn == 0
    off = Episode(ObservationConfig(), TaskConfig())
    off.start(0, (5.0, 0.0), 0)
    off.observe(scan, (0.0, 0.0, 0.0), 0, steer=(-2.0, 0.5))
    assert off.turn == 0
    episode.start(1, (5.0, 0.0), 0)
    assert episode.turn == 0


def test_the_angle_is_checked():
    with pytest.raises(ValueError, match='rotate_to_plan'):
        TaskConfig(rotate_to_plan=-0.1)
    with pytest.raises(ValueError, match='rotate_to_plan'):
        TaskConfig(rotate_to_plan=float('nan'))
