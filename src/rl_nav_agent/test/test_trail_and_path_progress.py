"""Memory and the detour's reward (issue #30: mazes and offices time out):
core/trail.py's inputs of where the robot has been, and progress 'path' (core/task.py),
the reward's progress along the map's shortest path (core/plan.py's path_distance), in the
episode, the session and the layout strings that carry both."""

import math

import numpy as np
import pytest

from rl_nav_agent.core import trail
from rl_nav_agent.core.episode import Episode
from rl_nav_agent.core.observation import ObservationConfig, build_observation, parse_layout
from rl_nav_agent.core.plan import GridPlanner, path_field
from rl_nav_agent.core.session import RobotSession
from rl_nav_agent.core.task import TaskConfig, evaluate_step, parse_reward_layout

RES = 0.05
SCAN = {'ranges': [3.0] * 36, 'angle_min': -math.pi, 'angle_increment': math.pi / 18,
        'range_min': 0.1, 'range_max': 3.5}


def line(start, end, n):
    return np.linspace(start, end, n)


# ---- core/trail.py ----------------------------------------------------------------------
def test_no_past_reads_zero_and_the_last_second_is_left_out():
    assert not trail.trail_features([], (0, 0, 0), 2.0).any()
    recent = line((-1.0, 0.0), (-0.3, 0.0), trail.SKIP_STEPS)     # only the last second
    f = trail.trail_features(recent, (0, 0, 0), 2.0)
    assert not f[:-1].any()


def test_the_way_it_came_reads_behind_and_turns_with_the_robot():
    past = np.vstack([line((-1.9, 0.0), (-0.3, 0.0), 30), np.zeros((trail.SKIP_STEPS, 2))])
    f = trail.trail_features(past, (0, 0, 0), 2.0)
    behind = trail.TRAIL_SECTORS // 2
    assert f[behind] > 0 and np.count_nonzero(f[:-1]) == 1, f
    turned = trail.trail_features(past, (0, 0, math.pi), 2.0)        # facing where it came
    assert turned[0] == pytest.approx(f[behind]) and np.count_nonzero(turned[:-1]) == 1
    left = trail.trail_features(past, (0, 0, math.pi / 2), 2.0)      # facing +y: x- is left
    assert left[2] == pytest.approx(f[behind])                       # counter-clockwise
    assert trail.trail_features(past, (0, 0, 0), 1.0)[behind] < f[behind]   # a shorter reach


def test_staying_put_reads_in_the_last_entry_not_as_a_direction_and_counts_clip():
    still = np.zeros((trail.STAY_STEPS, 2)) + (0.02, 0.0)
    f = trail.trail_features(still, (0, 0, 0), 2.0)
    assert f[-1] == 1.0 and not f[:-1].any()
    circling = np.vstack([np.tile(line((0.5, 0.0), (0.6, 0.0), 10), (40, 1)),
                          np.zeros((trail.SKIP_STEPS, 2))])
    g = trail.trail_features(circling, (0, 0, 0), 2.0)
    assert g[0] == 1.0 and g.max() <= 1.0 and g.min() >= 0.0       # 400 positions, clipped


def test_the_trail_layout_parses_back_and_the_observation_grows_by_its_entries():
    cfg = ObservationConfig(motion_scale=0.5, trail_radius=2.0)
    assert 'm0.5lv2w0.2' in cfg.layout and parse_layout(cfg.layout).layout == cfg.layout
    assert parse_layout(cfg.layout).trail_radius == 2.0
    assert cfg.dim == ObservationConfig(motion_scale=0.5).dim + trail.DIM
    assert parse_layout(ObservationConfig().layout).trail_radius == 0.0
    with pytest.raises(ValueError, match='trail'):
        build_observation(np.ones(20), (0, 0, 0), (1, 0), (0, 0), cfg, np.zeros(20),
                          np.ones(20))
    with pytest.raises(ValueError, match='trail_radius'):
        ObservationConfig(trail_radius=-1.0)


def test_an_episode_remembers_its_own_positions_and_forgets_them_at_the_next():
    cfg = ObservationConfig(trail_radius=2.0)
    ep = Episode(cfg, TaskConfig())
    ep.start(0, (5.0, 0.0), 0)
    for k in range(40):
        obs, _ = ep.observe(SCAN, (0.05 * k, 0.0, 0.0), k * 100_000_000)
    entries = obs[cfg.dim - cfg.sectors - trail.DIM:cfg.dim - cfg.sectors]
    assert entries[trail.TRAIL_SECTORS // 2] > 0        # where it came from: behind
    assert len(ep.trail) == 40
    ep.start(1, (5.0, 0.0), 0)
    obs, _ = ep.observe(SCAN, (0.0, 0.0, 0.0), 0)
    assert not obs[cfg.dim - cfg.sectors - trail.DIM:cfg.dim - cfg.sectors].any()


# ---- progress 'path' --------------------------------------------------------------------
def test_the_path_distance_is_the_straight_one_in_the_open_and_longer_round_a_wall(room_with_wall):
    open_room = np.zeros((80, 120), np.int8)
    field = path_field(open_room, (0.0, 0.0), RES, (5.0, 1.0))
    assert field.path_distance((1.0, 1.0)) == pytest.approx(4.0, abs=0.1)
    near = [field.path_distance((1.0 + 0.02 * k, 1.0)) for k in range(10)]
    assert np.all(np.diff(near) < 0) and np.all(np.abs(np.diff(near)) < 0.05)  # smooth
    walled = path_field(room_with_wall, (0.0, 0.0), RES, (5.0, 1.0))
    assert walled.path_distance((1.0, 1.0)) > 2 * math.hypot(2.0, 2.0)   # via the gap
    assert math.isinf(walled.path_distance((9.0, 1.0)))          # off the map
    assert path_field(room_with_wall, (0.0, 0.0), RES, (3.0, 1.0)) is None   # in the wall
    assert math.isinf(GridPlanner(open_room, (0, 0), RES, 0.18).path_distance((1.0, 1.0)))


def test_the_path_progress_is_named_in_the_reward_layout_and_needs_the_dense_reward():
    task = TaskConfig(progress='path')
    assert task.reward_layout.endswith(':path')
    assert parse_reward_layout(task.reward_layout) == task
    assert parse_reward_layout(TaskConfig().reward_layout).progress == 'straight'
    with pytest.raises(ValueError, match='dense'):
        TaskConfig(progress='path', reward='sparse')
    with pytest.raises(ValueError, match='progress'):
        TaskConfig(progress='geodesic')
    with pytest.raises(ValueError, match='not a reward layout'):
        parse_reward_layout(TaskConfig().reward_layout + ':geodesic')
    step = evaluate_step(task, 3.0, 2.9, False, 1, progress=-0.1)   # a detour's step
    assert step.reward == pytest.approx(-0.1 - task.step_cost)


def test_an_episode_rewards_progress_along_its_potential_and_never_across_two():
    task = TaskConfig(progress='path')
    ep = Episode(ObservationConfig(), task)
    ep.start(0, (5.0, 0.0), 0)

    def doubled(xy):                      # a made-up path twice as long as the straight one
        return 2.0 * math.hypot(5.0 - xy[0], -xy[1])

    steps = iter(range(100))

    def rewards(potentials):
        out = []
        for potential, k in zip(potentials, steps):
            if potential is not ep.potential:
                ep.use_path(potential)
            obs, distance = ep.observe(SCAN, (0.1 * k, 0.0, 0.0), k * 100_000_000)
            closed = ep.close_step(obs, distance, False)
            if closed is not None:
                out.append(closed[1].reward + task.step_cost)
            ep.act(obs, distance, np.zeros(2), 0.0, 0.0, 0)
        return out
    assert rewards([doubled] * 3) == pytest.approx([0.2, 0.2])
    other = (lambda xy: doubled(xy) + 7.0)   # a new map: the step across counts straight
    assert rewards([other, other]) == pytest.approx([0.1, 0.2])
    assert rewards([None, None]) == pytest.approx([0.1, 0.1])     # none known: straight
    straight = Episode(ObservationConfig(), TaskConfig())          # progress 'straight'
    straight.start(0, (5.0, 0.0), 0)
    straight.use_path(doubled)
    straight.observe(SCAN, (0.0, 0.0, 0.0), 0)
    assert straight.last_path is None


def test_a_session_gives_each_episode_the_path_of_its_map_and_goal(room_with_wall):
    session = RobotSession('', ObservationConfig(), TaskConfig(progress='path'))
    session.take_map(room_with_wall, (0.0, 0.0), RES)      # before any episode: kept
    assert session.episode.potential is None
    session.begin_reset(0.0)
    session.reset_done(3, (5.0, 1.0), (1.0, 1.0, 0.0), 7, 0, keep_goal=False)
    assert session.episode.potential((1.0, 1.0)) > 2 * math.hypot(2.0, 2.0)  # via the gap
    session.take_map(np.zeros((80, 120), np.int8), (0.0, 0.0), RES)   # the room changed
    assert session.episode.potential((1.0, 1.0)) == pytest.approx(4.0, abs=0.1)
    session.set_goal((5.0, 3.0))
    assert session.episode.potential((5.0, 1.0)) == pytest.approx(2.0, abs=0.1)
    plain = RobotSession('', ObservationConfig(), TaskConfig())
    plain.take_map(room_with_wall, (0.0, 0.0), RES)
    plain.begin_reset(0.0)
    plain.reset_done(3, (5.0, 1.0), (1.0, 1.0, 0.0), 7, 0, keep_goal=False)
    assert plain.episode.potential is None
