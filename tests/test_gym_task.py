"""rl_nav_tools.gym_task: the agent's task behind gymnasium's API, checked by gymnasium's
own environment checker, and the same episodes as nav_task for the same reset seed."""

import numpy as np
from gymnasium.utils.env_checker import check_env

from rl_nav_common.episodes import eval_seeds
from rl_nav_tools.gym_task import NavTaskEnv
from rl_nav_tools.nav_task import NavTask


def test_gymnasium_checker_accepts_it():
    check_env(NavTaskEnv(seed=0), skip_render_check=True)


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
        if term or trunc:
            break
    assert term or trunc
    assert info['outcome'] in ('goal', 'collision', 'timeout')
    assert env.observation_space.contains(a) and env.observation_space.shape == (25,)
