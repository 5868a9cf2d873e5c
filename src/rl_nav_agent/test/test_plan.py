"""core/plan.py: plans on an occupancy grid keep the footprint clear and end at the goal,
goals that cannot be planned to say why, and the follower steers for a point along a
usable plan only."""

import math

import numpy as np
import pytest

from rl_nav_agent.core.episode import Episode
from rl_nav_agent.core.observation import ObservationConfig, goal_features
from rl_nav_agent.core.plan import GridPlanner, PlanFollower, lookahead_point, steering_point
from rl_nav_agent.core.session import RobotSession, Step
from rl_nav_agent.core.task import TaskConfig

RES = 0.05


def test_a_plan_goes_through_the_gap_clear_of_every_obstacle_and_ends_at_the_goal(room_with_wall):
    cells = room_with_wall
    planner = GridPlanner(cells, (0.0, 0.0), RES, radius=0.18)
    assert planner.set_goal((5.0, 1.0)) is None
    points = planner.plan((1.0, 1.0))
    assert len(points) > 10 and tuple(points[-1]) == (5.0, 1.0)
    assert math.hypot(*(points[0] - (1.0, 1.0))) < 0.1
    assert points[:, 1].max() > 3.0                                # through the gap
    occupied = np.argwhere(cells >= 50)[:, ::-1] * RES + RES / 2     # (x, y) of the cells
    nearest = [np.min(np.hypot(*(occupied - p).T)) for p in points[:-1]]
    assert min(nearest) >= 0.18 + RES / 2, min(nearest)           # the footprint clear
    again = planner.plan((2.0, 1.5))                                # from elsewhere: cheap
    assert tuple(again[-1]) == (5.0, 1.0)


def test_goals_that_cannot_be_planned_to_say_why_and_a_closed_room_has_no_plan(room_with_wall):
    cells = room_with_wall
    planner = GridPlanner(cells, (0.0, 0.0), RES, radius=0.18)
    assert 'outside the map' in planner.set_goal((9.0, 1.0))
    assert len(planner.plan((1.0, 1.0))) == 0
    assert 'inside an obstacle' in planner.set_goal((3.0, 1.0))
    cells[:, 59:61] = 100                                            # the gap closed
    planner = GridPlanner(cells, (0.0, 0.0), RES, radius=0.18)
    assert planner.set_goal((5.0, 1.0)) is None
    assert len(planner.plan((1.0, 1.0))) == 0
    with pytest.raises(ValueError, match='resolution'):
        GridPlanner(cells, (0.0, 0.0), 0.0, radius=0.18)


def test_the_map_is_pooled_to_the_planning_resolution_keeping_thin_obstacles():
    cells = np.zeros((40, 41), np.int8)
    cells[:, 20] = 100                                               # one 5 cm cell wide
    planner = GridPlanner(cells, (-1.0, -1.0), RES, radius=0.1, resolution=0.1)
    assert planner.shape == (21, 20) and planner.resolution == pytest.approx(0.1)
    assert planner.set_goal((0.9, 0.0)) is None
    assert len(planner.plan((-0.9, 0.0))) == 0                       # the wall still closes


def test_the_lookahead_point_is_along_the_path_beyond_the_robot():
    path = np.stack([np.linspace(0, 5, 51), np.zeros(51)], 1)
    point, off = lookahead_point(path, (1.0, 0.3), 1.5)
    assert point == pytest.approx((2.5, 0.0)) and off == pytest.approx(0.3)
    assert lookahead_point(path, (4.5, 0.0), 1.5)[0] == pytest.approx((5.0, 0.0))
    assert lookahead_point(path[-1:], (4.0, 0.0), 1.5)[0] == pytest.approx((5.0, 0.0))


def test_the_steering_point_has_the_lookahead_bearing_and_the_paths_length_left():
    corner = np.array([(0.0, 0.0), (0.0, 1.0), (0.0, 2.0), (1.0, 2.0), (2.0, 2.0), (3.0, 2.0)])
    point, off = steering_point(corner, (0.1, 0.0), 1.0)       # 1 m along: (0, 1); 5 m left
    assert off == pytest.approx(0.1)
    assert math.hypot(point[0] - 0.1, point[1]) == pytest.approx(5.0)
    assert math.atan2(point[1], point[0] - 0.1) == pytest.approx(math.atan2(1.0, -0.1))
    # past the corner the lookahead point is the goal: shown as it is
    assert steering_point(corner, (1.0, 2.0), 3.0)[0] == pytest.approx((3.0, 2.0))
    assert steering_point(corner[-1:], (2.0, 2.0), 1.0)[0] == pytest.approx((3.0, 2.0))


def test_the_follower_uses_fresh_plans_to_its_goal_that_it_is_near():
    path = np.stack([np.linspace(0, 5, 51), np.zeros(51)], 1)
    follower = PlanFollower(lookahead=1.0, timeout_ns=2_000_000_000)
    assert follower.subgoal((0.0, 0.0), (5.0, 0.0), 0) is None       # no plan yet
    follower.take(path, 1_000_000_000)
    # the lookahead point's bearing at the path's length left: here the goal itself
    assert follower.subgoal((0.0, 0.0), (5.0, 0.0), 2_000_000_000) == pytest.approx((5.0, 0.0))
    assert follower.subgoal((0.0, 0.0), (5.0, 0.0), 3_500_000_000) is None    # stale
    assert follower.subgoal((0.0, 0.0), (5.0, 2.0), 2_000_000_000) is None    # other goal
    assert follower.subgoal((2.0, 1.5), (5.0, 0.0), 2_000_000_000) is None    # left it
    # made before this episode began: from the last episode's pose, or on its map
    assert follower.subgoal((0.0, 0.0), (5.0, 0.0), 2_000_000_000, 1_500_000_000) is None
    assert follower.subgoal((0.0, 0.0), (5.0, 0.0), 2_000_000_000, 1_000_000_000) \
        == pytest.approx((5.0, 0.0))
    ageless = PlanFollower(lookahead=1.0, timeout_ns=0)
    ageless.take(path, 0)
    assert ageless.subgoal((0.0, 0.0), (5.0, 0.0), 10**15) == pytest.approx((5.0, 0.0))
    off = PlanFollower(lookahead=0.0, timeout_ns=2_000_000_000)
    off.take(path, 0)
    assert off.subgoal((0.0, 0.0), (5.0, 0.0), 0) is None


def scan(n=36):
    return {'ranges': [3.0] * n, 'angle_min': -math.pi, 'angle_increment': 2 * math.pi / n,
            'range_min': 0.1, 'range_max': 3.5}


def test_the_policy_sees_the_subgoal_and_the_episode_keeps_its_goal():
    cfg = ObservationConfig()
    r = RobotSession('', cfg, TaskConfig())
    r.follower = PlanFollower(lookahead=1.0, timeout_ns=10**10)
    r.follower.take([(0.0, 0.0), (0.0, 2.0), (3.0, 2.0)], 0)          # an L round a wall
    r.set_goal((3.0, 2.0))
    assert r.start_here()
    seen = r.observe(Step(0, (0.0, 0.0, 0.0), scan(), False))
    # toward the point 1 m along (0, 1), as far off as the path is long (5 m)
    toward = goal_features((0.0, 0.0, 0.0), (0.0, 5.0), cfg)
    assert seen.obs[cfg.sectors:cfg.sectors + 3] == pytest.approx(toward, abs=1e-6)
    assert seen.distance == pytest.approx(math.hypot(3.0, 2.0))     # rewards: the goal's
    plain = Episode(cfg, TaskConfig())
    plain.start(0, (3.0, 2.0), 0)
    obs, _ = plain.observe(scan(), (0.0, 0.0, 0.0), 0)
    assert obs[cfg.sectors:cfg.sectors + 3] == pytest.approx(
        goal_features((0.0, 0.0, 0.0), (3.0, 2.0), cfg), abs=1e-6)
