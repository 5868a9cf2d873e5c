"""The navigation task that the nodes learn, as a registered gymnasium environment (for
stable-baselines3, CleanRL or any gymnasium library): nav_task.NavTask behind gymnasium's
API, so the observation vector, action scaling, reward and episode ends are the agent's own
code (rl_nav_agent.core), and the simulator is rl_nav_sim's core.

    import gymnasium as gym
    env = gym.make('rl_nav_tools.learning.gym_task:RlNav-v0')   # imports the module
    import rl_nav_tools.learning.gym_task             # or: import it, which registers ...
    env = gym.make('RlNav-v0')                        # ... the ids below
    envs = gym.make_vec('RlNav-v0', num_envs=8)       # 8 robots in ONE simulator

Observation (observation='agent', the default): the agent's Box(sectors + 5) vector in
[0, 1] / [-1, 1] (rl_nav_agent.core.observation); observation='raw' gives rl_nav_sim's own
NavEnv instead (scan, pose and goal in the world frame, (v, w) actions, its plain reward).
Actions: Box(-1, 1, (2,)), scaled to (v, w) by the agent's task code.

reset(seed=s) starts the episode of reset seed s (the held-out evaluation seeds are
rl_nav_common.episodes.eval_seeds(n)); without one, a training seed is drawn from the
environment's own generator. info['outcome'] names how an episode ended ('goal',
'collision', 'timeout').

The vector environment steps all its robots with one Simulator.step call (separate arenas:
robots do not see each other) and resets a finished robot in the same step, gymnasium's
SAME_STEP autoreset: the last observation of the finished episode is in
info['final_obs'][i] and its outcome in info['final_info'].
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv

from rl_nav_agent.core import outcomes
from rl_nav_agent.core.observation import ObservationConfig
from rl_nav_agent.core.task import TaskConfig
from rl_nav_common.episodes import EVAL_SEED_BASE
from rl_nav_tools.learning.nav_task import NavTask

ENV_ID = 'RlNav-v0'


def observation_space(cfg: ObservationConfig) -> spaces.Box:
    """Bearing cos/sin and previous action in [-1, 1]; every other entry in [0, 1]."""
    low = np.zeros(cfg.dim, np.float32)
    low[cfg.sectors + 1:cfg.sectors + 5] = -1.0
    return spaces.Box(low, np.ones(cfg.dim, np.float32), dtype=np.float32)


ACTION_SPACE = spaces.Box(-1.0, 1.0, (2,), np.float32)


def _outcome_name(outcome) -> str:
    return outcomes.NAMES.get(outcome, str(outcome))


class NavTaskEnv(gym.Env):
    metadata = {'render_modes': []}

    def __init__(self, world: str = 'random_obstacles', seed: int = 0,
                 obs_cfg: ObservationConfig = ObservationConfig(),
                 task_cfg: TaskConfig = TaskConfig()):
        self.task = NavTask(world, seed=seed, obs_cfg=obs_cfg, task_cfg=task_cfg)
        self.observation_space = observation_space(obs_cfg)
        self.action_space = ACTION_SPACE

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        if seed is None:      # a training episode drawn from gymnasium's own generator
            seed = int(self.np_random.integers(0, EVAL_SEED_BASE))
        return self.task.reset(seed).astype(np.float32), {}

    def step(self, action):
        obs, reward, terminated, truncated, outcome = self.task.step(action)
        info = {'outcome': _outcome_name(outcome)} if terminated or truncated else {}
        return obs.astype(np.float32), float(reward), bool(terminated), bool(truncated), info


class NavTaskVectorEnv(VectorEnv):
    """num_envs robots of one simulator, stepped together (see the module docstring)."""

    metadata = {'autoreset_mode': AutoresetMode.SAME_STEP, 'render_modes': []}

    def __init__(self, num_envs: int = 8, world: str = 'random_obstacles', seed: int = 0,
                 obs_cfg: ObservationConfig = ObservationConfig(),
                 task_cfg: TaskConfig = TaskConfig()):
        if num_envs < 1:
            raise ValueError(f'num_envs must be >= 1, got {num_envs}')
        self.num_envs = num_envs
        self.task = NavTask(world, seed=seed, obs_cfg=obs_cfg, task_cfg=task_cfg,
                            n_robots=num_envs)
        self.single_observation_space = observation_space(obs_cfg)
        self.single_action_space = ACTION_SPACE
        self.observation_space = gym.vector.utils.batch_space(
            self.single_observation_space, num_envs)
        self.action_space = gym.vector.utils.batch_space(ACTION_SPACE, num_envs)
        self._np_random = None

    def _episode_seed(self) -> int:
        return int(self.np_random.integers(0, EVAL_SEED_BASE))

    def reset(self, *, seed=None, options=None):
        """seed: an int seeds the generator that draws every robot's episodes; a list of
        num_envs ints gives each robot that reset seed (robot i gets the room of seed s and
        the start and goal of (s, i), as in sim_node; robot 0's is the held-out episode)."""
        if isinstance(seed, (list, tuple, np.ndarray)):
            if len(seed) != self.num_envs:
                raise ValueError(f'{len(seed)} seeds for {self.num_envs} robots')
            self._np_random, _ = gym.utils.seeding.np_random(int(seed[0]))
            seeds = [int(s) for s in seed]
        else:
            if seed is not None or self._np_random is None:
                self._np_random, _ = gym.utils.seeding.np_random(seed)
            seeds = [self._episode_seed() for _ in range(self.num_envs)]
        obs = np.stack([self.task.reset_robot(i, s) for i, s in enumerate(seeds)])
        return obs.astype(np.float32), {}

    def step(self, actions):
        actions = np.asarray(actions, np.float32).reshape(self.num_envs, 2)
        obs, rewards, terminated, truncated, ends = self.task.step_all(actions)
        obs = obs.astype(np.float32)
        infos = {}
        for i in np.flatnonzero(terminated | truncated):
            infos = self._add_info(infos, {'final_obs': obs[i].copy(),
                                           'final_info': {'outcome': _outcome_name(ends[i])}},
                                   int(i))
            obs[i] = self.task.reset_robot(int(i), self._episode_seed())
        return obs, rewards.astype(np.float64), terminated, truncated, infos


def make(observation: str = 'agent', world: str = 'random_obstacles', seed: int = 0,
         **kwargs) -> gym.Env:
    """gym.make's entry point: the agent's task, or rl_nav_sim's raw NavEnv."""
    if observation == 'agent':
        return NavTaskEnv(world, seed, **kwargs)
    if observation == 'raw':
        from rl_nav_sim.gym_env import NavEnv
        return NavEnv(world, **kwargs)
    raise ValueError(f"observation must be 'agent' or 'raw', got {observation!r}")


def make_vector(num_envs: int = 8, observation: str = 'agent', world: str = 'random_obstacles',
                seed: int = 0, **kwargs) -> VectorEnv:
    """gym.make_vec's entry point (vector_entry_point): robots of one simulator."""
    if observation != 'agent':
        raise ValueError("the one-simulator vector environment has observation='agent' only; "
                         "use vectorization_mode='sync' for 'raw'")
    return NavTaskVectorEnv(num_envs, world, seed, **kwargs)


if ENV_ID not in gym.registry:
    gym.register(ENV_ID, entry_point='rl_nav_tools.learning.gym_task:make',
                 vector_entry_point='rl_nav_tools.learning.gym_task:make_vector')
