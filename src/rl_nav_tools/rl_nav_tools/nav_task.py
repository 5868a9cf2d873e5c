"""The navigation task in one process, for benchmarks, learning tests and studies:
rl_nav_sim's simulator core with rl_nav_agent's own observation, reward and episode code
(the same core/episode.py the agent node runs), so figures measured here are about the
task the nodes learn over ROS, without the topics.

    env = NavTask(seed=0)
    obs = env.reset(seed=123)
    obs, reward, terminated, truncated, outcome = env.step(action)   # action in [-1, 1]^2
"""

from __future__ import annotations

import math

import numpy as np

from rl_nav_agent.core.episode import Episode
from rl_nav_agent.core.observation import ObservationConfig
from rl_nav_agent.core.task import TaskConfig, action_to_command
from rl_nav_common.episodes import EVAL_SEED_BASE
from rl_nav_sim.physics.simulator import Simulator


class NavTask:
    def __init__(self, world: str = 'random_obstacles', seed: int = 0,
                 obs_cfg: ObservationConfig = ObservationConfig(),
                 task_cfg: TaskConfig = TaskConfig()):
        self.sim = Simulator(world, 1, seed=seed)
        self.obs_cfg, self.task_cfg = obs_cfg, task_cfg
        self.episode = Episode(obs_cfg, task_cfg)
        self.rng = np.random.default_rng([seed, 11])
        self.lidar = self.sim.lidar_cfg
        self._last = None
        self.poses = []

    @property
    def obs_dim(self) -> int:
        return self.obs_cfg.dim

    def _observe(self, o):
        scan = {'ranges': o.scans[0], 'angle_min': self.lidar.angle_min,
                'angle_increment': self.lidar.angle_increment,
                'range_min': self.lidar.range_min, 'range_max': self.lidar.range_max}
        pose = tuple(float(v) for v in o.poses[0])
        self.poses.append(pose)
        obs, distance = self.episode.observe(scan, pose, int(round(o.time * 1e9)))
        return obs, distance, bool(o.contact[0])

    def reset(self, seed: int | None = None) -> np.ndarray:
        seed = int(self.rng.integers(0, EVAL_SEED_BASE)) if seed is None else seed
        result = self.sim.reset(0, seed=seed)
        self.episode.start(result.episode_id, result.goal, int(round(result.time * 1e9)))
        self.poses = []
        obs, distance, _ = self._observe(self.sim.observe())
        self._last = (obs, distance)
        return obs

    def step(self, action):
        obs, distance = self._last
        action = np.asarray(action, np.float32)
        self.episode.act(obs, distance, action, 0.0, math.nan, 0)
        v, w = action_to_command(self.task_cfg, np.clip(action, -1.0, 1.0))
        nxt, distance, contact = self._observe(self.sim.step(np.array([[v, w]])))
        _, out = self.episode.close_step(nxt, distance, contact)
        self._last = (nxt, distance)
        return nxt, out.reward, out.terminated, out.truncated, out.outcome
