"""core/danger.py: the time-to-collision danger, and its reward term in core/task.py."""

import math

import numpy as np
import pytest

from rl_nav_agent.core.danger import NOISE, danger
from rl_nav_agent.core.episode import Episode
from rl_nav_agent.core.observation import ObservationConfig
from rl_nav_agent.core.task import TaskConfig, evaluate_step, parse_reward_layout


def test_a_still_world_is_no_danger_however_near():
    assert danger([0.25, 3.5, 1.0], [0.0, 0.0, 0.0], 1.5, 0.2) == 0.0


def test_an_approaching_surface_costs_by_its_time_to_contact():
    # gap 0.75 m at 0.5 m/s: 1.5 s, the horizon: no danger yet
    assert danger([0.95], [-0.5], 1.5, 0.2) == pytest.approx(0.0)
    # gap 0.375 m at 0.5 m/s: 0.75 s, half the horizon
    assert danger([0.575], [-0.5], 1.5, 0.2) == pytest.approx(0.5)
    # at contact
    assert danger([0.15], [-0.5], 1.5, 0.2) == pytest.approx(1.0)
    # the shortest time counts; a surface moving away is none
    assert danger([0.575, 0.3], [-0.5, 0.4], 1.5, 0.2) == pytest.approx(0.5)


def test_closing_speeds_within_the_readings_noise_are_no_motion():
    assert danger([0.25], [-0.9 * NOISE], 1.5, 0.2) == 0.0


def test_the_reward_pays_the_danger_at_its_weight():
    cfg = TaskConfig(ttc_weight=0.3)
    calm = evaluate_step(cfg, 2.0, 1.9, False, 1)
    threatened = evaluate_step(cfg, 2.0, 1.9, False, 1, danger=0.5)
    assert calm.reward - threatened.reward == pytest.approx(0.15)


def test_the_reward_layout_carries_the_danger_term():
    cfg = TaskConfig(ttc_weight=0.3, ttc_horizon=1.25, progress='path')
    assert cfg.reward_layout.endswith(':path:ttc0.3h1.25')
    back = parse_reward_layout(cfg.reward_layout)
    assert (back.ttc_weight, back.ttc_horizon, back.progress) == (0.3, 1.25, 'path')
    assert parse_reward_layout(TaskConfig().reward_layout).ttc_weight == 0.0


def test_bad_weights_and_a_danger_without_closing_speeds_are_refused():
    with pytest.raises(ValueError, match='ttc_weight'):
        TaskConfig(ttc_weight=-1.0)
    with pytest.raises(ValueError, match='ttc_horizon'):
        TaskConfig(ttc_weight=0.3, ttc_horizon=0.0)
    with pytest.raises(ValueError, match='dense reward'):
        TaskConfig(ttc_weight=0.3, reward='sparse')
    with pytest.raises(ValueError, match='motion_scale'):
        Episode(ObservationConfig(), TaskConfig(ttc_weight=0.3))


def test_an_episode_prices_a_disc_coming_at_a_standing_robot():
    obs_cfg = ObservationConfig(motion_scale=0.5)
    ep = Episode(obs_cfg, TaskConfig(ttc_weight=1.0))
    ep.start(0, (3.0, 0.0), 0)
    n = 271
    angle_min, inc = -0.75 * math.pi, 1.5 * math.pi / (n - 1)

    def scan(disc_at):
        a = angle_min + np.arange(n) * inc
        r = np.full(n, np.inf)
        # a flat face 0.6 m wide square to the robot, disc_at m ahead
        ahead = np.abs(np.tan(a) * disc_at) < 0.3
        r[ahead & (np.abs(a) < 1)] = disc_at / np.cos(a[ahead & (np.abs(a) < 1)])
        return {'ranges': r, 'angle_min': angle_min, 'angle_increment': inc,
                'range_min': 0.05, 'range_max': 3.5}

    rewards = []
    for k, at in enumerate([1.2, 1.15, 1.1, 1.05, 1.0, 0.95, 0.9]):   # 0.5 m/s closer
        obs, dist = ep.observe(scan(at), (0.0, 0.0, 0.0), int(k * 1e8))
        step = ep.close_step(obs, dist, False)
        if step is not None:
            rewards.append(step[0].reward)
        ep.act(obs, dist, np.array([-1.0, 0.0]), 0.0, 0.0, 0)
    # at 0.9 m the gap is 0.7 m, 1.4 s at 0.5 m/s: danger 1 - 1.4 / 1.5
    assert ep.danger == pytest.approx(1 - 1.4 / 1.5, abs=0.03)
    assert rewards[-1] == pytest.approx(-0.01 - ep.danger)
