"""rl_nav_tools.learning.gym_task: the agent's task as the registered gymnasium id RlNav-v0,
checked by gymnasium's own environment checker, the same episodes as nav_task for the same
reset seed, a vector environment of robots in one simulator, and stable-baselines3 training
on it."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import rl_nav_tools.learning.gym_task  # noqa: F401  (registers RlNav-v0)
from rl_nav_agent.core.observation import ObservationConfig
from rl_nav_common.episodes import eval_seeds
from rl_nav_tools.learning.gym_task import NavTaskEnv, NavTaskVectorEnv
from rl_nav_tools.learning.nav_task import NavTask

SECTORS = ObservationConfig().sectors


def test_gymnasium_checker_accepts_the_registered_id():
    env = gym.make('RlNav-v0')
    assert isinstance(env.unwrapped, NavTaskEnv)
    check_env(env.unwrapped, skip_render_check=True)
    by_module = gym.make('rl_nav_tools.learning.gym_task:RlNav-v0')
    assert by_module.observation_space == env.observation_space
    raw = gym.make('RlNav-v0', observation='raw')
    assert set(raw.observation_space.spaces) == {'scan', 'pose', 'goal'}
    with pytest.raises(ValueError, match="'agent' or 'raw'"):
        gym.make('RlNav-v0', observation='pixels')


def test_same_episode_as_the_task_for_a_seed_and_outcome_at_the_end():
    seed = eval_seeds(1)[0]
    env, task = NavTaskEnv(seed=1), NavTask(seed=2)
    obs, _ = env.reset(seed=seed)
    assert np.allclose(obs, task.reset(seed))
    action = np.array([1.0, 0.2], np.float32)
    for _ in range(1000):
        a, r, term, trunc, info = env.step(action)
        b, r2, term2, trunc2, _ = task.step(action)
        assert np.allclose(a, b) and r == r2 and (term, trunc) == (term2, trunc2)
        assert env.observation_space.contains(a)                  # bounded, and holds
        if term or trunc:
            break
    assert term or trunc
    assert info['outcome'] in ('goal', 'collision', 'timeout')
    assert env.observation_space.shape == (45,)          # 20 sectors, 5, 20 passages


def test_vector_env_steps_robots_of_one_simulator_and_resets_them_in_the_same_step():
    envs = gym.make_vec('RlNav-v0', num_envs=3)
    assert isinstance(envs, NavTaskVectorEnv) and envs.task.n_robots == 3
    seeds = eval_seeds(3)
    obs, _ = envs.reset(seed=seeds)
    assert obs.shape == (3, 45) and envs.observation_space.contains(obs)
    single = NavTask(seed=5)           # robot 0: the same episode as on its own, whatever
    assert np.allclose(obs[0], single.reset(seeds[0]))          # the other robots do
    rng = np.random.default_rng(0)
    finished, matched = [], True
    for _ in range(400):
        actions = rng.uniform(-1, 1, (3, 2)).astype(np.float32)
        actions[:, 0] = 1.0
        obs, rewards, term, trunc, infos = envs.step(actions)
        if matched:
            o, r, t1, t2, _ = single.step(actions[0])
            assert np.allclose(infos['final_obs'][0] if (term[0] or trunc[0]) else obs[0], o)
            assert rewards[0] == pytest.approx(r)
            matched = not (t1 or t2)
        assert envs.observation_space.contains(obs)
        for i in np.flatnonzero(term | trunc):
            assert infos['_final_obs'][i]
            finished.append(infos['final_info']['outcome'][i])
            act = slice(SECTORS + 3, SECTORS + 5)                # the previous action
            assert np.isclose(obs[i][act], 0).all()              # a fresh episode: no
    assert len(finished) >= 3                                    # previous action yet
    assert set(finished) <= {'goal', 'collision', 'timeout'}


def test_stable_baselines3_sac_trains_on_it():
    from stable_baselines3 import SAC
    from stable_baselines3.common.monitor import Monitor
    env = Monitor(gym.make('RlNav-v0', seed=0))
    model = SAC('MlpPolicy', env, learning_starts=500, batch_size=64, seed=0,
                policy_kwargs={'net_arch': [64, 64]}, device='cpu')
    before = [p.detach().clone() for p in model.policy.actor.parameters()]
    model.learn(total_timesteps=2500)
    assert model.num_timesteps == 2500 and model.replay_buffer.size() == 2500
    assert len(env.get_episode_rewards()) >= 5                  # episodes ended and reset
    assert any(not np.allclose(a, b.detach()) for a, b in
               zip(before, model.policy.actor.parameters()))    # 2000 gradient steps
    action, _ = model.predict(env.reset(seed=eval_seeds(1)[0])[0], deterministic=True)
    assert action.shape == (2,) and np.all(np.abs(action) <= 1.0)
