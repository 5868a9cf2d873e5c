"""The navigation task that the nodes learn, as a gymnasium Env (for stable-baselines3,
CleanRL or any gymnasium library): nav_task.NavTask behind gymnasium's API, so the
observation vector, action scaling, reward and episode ends are the agent's own code.

    env = NavTaskEnv(seed=0)            # Box(25,) observations, Box(-1, 1, (2,)) actions
    obs, info = env.reset()
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())

reset(seed=s) starts the episode of reset seed s (the held-out evaluation seeds are
rl_nav_common.episodes.eval_seeds); without one, a training seed is drawn.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from rl_nav_agent.core import outcomes
from rl_nav_agent.core.observation import ObservationConfig
from rl_nav_tools.nav_task import NavTask


class NavTaskEnv(gym.Env):
    metadata = {'render_modes': []}

    def __init__(self, world: str = 'random_obstacles', seed: int = 0,
                 obs_cfg: ObservationConfig = ObservationConfig()):
        self.task = NavTask(world, seed=seed, obs_cfg=obs_cfg)
        self.observation_space = spaces.Box(-np.inf, np.inf, (self.task.obs_dim,), np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, (2,), np.float32)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        return self.task.reset(seed).astype(np.float32), {}

    def step(self, action):
        obs, reward, terminated, truncated, outcome = self.task.step(action)
        info = {}
        if terminated or truncated:
            info['outcome'] = outcomes.NAMES.get(outcome, str(outcome))
        return obs.astype(np.float32), float(reward), bool(terminated), bool(truncated), info
