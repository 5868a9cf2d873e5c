"""The gymnasium env, the renderer, and the parameter table behind config/sim.yaml."""

import pathlib

import gymnasium as gym
import numpy as np
import pytest
import yaml
from gymnasium.utils.env_checker import check_env
from PIL import Image

from rl_nav_sim.nodes import sim_params as params
from rl_nav_sim.gym_env import NavEnv, register
from rl_nav_sim.render import render_episode
from rl_nav_sim.environment.world import resolve_world

ROOT = pathlib.Path(__file__).resolve().parents[3]


# Physical units for actions and REP-117 (+-inf) scans are deliberate; the checker warns.
@pytest.mark.filterwarnings('ignore::UserWarning')
def test_env_passes_gymnasium_checks():
    check_env(NavEnv(), skip_render_check=True)


def test_env_is_deterministic_per_seed_and_episodes_end():
    env = NavEnv(max_steps=50)
    obs_a, info_a = env.reset(seed=7)
    obs_b, info_b = env.reset(seed=7)
    assert info_a['start'] == info_b['start']
    np.testing.assert_array_equal(obs_a['scan'], obs_b['scan'])
    ended = False
    for _ in range(60):
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        assert np.isfinite(reward)
        if terminated or truncated:
            ended = True
            assert terminated == (info['goal_reached'] or info['collision'])
            break
    assert ended


def test_driving_straight_to_the_goal_in_an_empty_room_reaches_it():
    env = NavEnv(world='empty_room')
    obs, info = env.reset(seed=0, options={'start': (1.0, 4.0, 0.0), 'goal': (5.0, 4.0)})
    total = 0.0
    for _ in range(200):
        obs, reward, terminated, truncated, info = env.step([0.5, 0.0])
        total += reward
        if terminated:
            break
    assert info['goal_reached'] and not info['collision']
    assert total == pytest.approx(4.0 - 0.3 + 10.0 - 0.01 * env._steps, abs=0.06)


def test_registered_with_gymnasium():
    register()
    env = gym.make('RlNavSim-v0', world='maze')
    obs, _ = env.reset(seed=1)
    assert obs['scan'].shape == (360,)


def test_render_writes_a_png(tmp_path):
    env = NavEnv(world='moving_obstacles')
    env.reset(seed=3)
    for _ in range(20):
        env.step([0.3, 0.4])
    frame = env.render()
    assert frame.ndim == 3 and frame.shape[2] == 3
    world = resolve_world('warehouse')
    path = tmp_path / 'episode.png'
    render_episode(world, [(1, 1, 0), (2, 1, 0.5), (3, 2, 1.0)], (8, 6), 0.18, path=path)
    image = Image.open(path)
    assert image.format == 'PNG' and image.size == (int(10.6 * 60), int(8.6 * 60))
    # the goal (green) is drawn where it belongs
    x, y = int((8 + 0.3) * 60), int(image.size[1] - (6 + 0.3) * 60)
    assert image.getpixel((x, y)) == (30, 170, 60)


def test_config_yaml_carries_exactly_the_node_defaults():
    data = yaml.safe_load((ROOT / 'src/rl_nav_sim/config/sim.yaml').read_text())
    values = data['/**']['ros__parameters']
    assert values == {p.name: p.default for p in params.PARAMS}
    assert all(p.description for p in params.PARAMS)
    params.check(values)


@pytest.mark.parametrize('name,value', [('mode', 'fast'), ('control_period', 0.0),
                                        ('lidar_beams', 0), ('real_time_factor', float('nan'))])
def test_out_of_range_parameters_are_refused(name, value):
    with pytest.raises(ValueError, match=f'parameter {name}'):
        params.check({name: value})
