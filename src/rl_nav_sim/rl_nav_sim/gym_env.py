"""A gymnasium Env over the simulator core: drive it without ROS, compare with other libraries.

Observation: {'scan': ranges (beams,) m (REP-117, +-inf), 'pose': (x, y, theta),
'goal': (x, y)} in the world frame. Action: (v m/s, w rad/s), bounded by the robot's limits.
The reward is a plain default (progress toward the goal, goal bonus, collision penalty, step
cost); rl_nav_agent's task module is the configurable one used in training over ROS.
"""

from __future__ import annotations


import gymnasium as gym
import numpy as np
from gymnasium import spaces

from rl_nav_sim.physics.lidar import LidarConfig
from rl_nav_sim.physics.robot import RobotConfig
from rl_nav_sim.environment.sampling import training_seed
from rl_nav_sim.physics.simulator import SimConfig, Simulator


class NavEnv(gym.Env):
    metadata = {'render_modes': ['rgb_array'], 'render_fps': 10}

    def __init__(self, world: str = 'random_obstacles', robot: RobotConfig = RobotConfig(),
                 lidar: LidarConfig = LidarConfig(), config: SimConfig = SimConfig(),
                 goal_tolerance: float = 0.3, max_steps: int = 500, goal_reward: float = 10.0,
                 collision_penalty: float = 10.0, step_cost: float = 0.01,
                 render_mode: str | None = None):
        self.sim = Simulator(world, 1, robot, lidar, config)
        self.goal_tolerance, self.max_steps = goal_tolerance, max_steps
        self.goal_reward, self.collision_penalty, self.step_cost = (
            goal_reward, collision_penalty, step_cost)
        self.render_mode = render_mode
        big = np.float32(1e6)
        self.observation_space = spaces.Dict({
            'scan': spaces.Box(-np.inf, np.inf, (lidar.beams,), np.float32),
            'pose': spaces.Box(-big, big, (3,), np.float32),
            'goal': spaces.Box(-big, big, (2,), np.float32)})
        self.action_space = spaces.Box(
            np.array([-robot.max_linear_velocity, -robot.max_angular_velocity], np.float32),
            np.array([robot.max_linear_velocity, robot.max_angular_velocity], np.float32))
        self._steps = 0
        self._trajectory = []
        self._obs = None

    def _pack(self, obs):
        return {'scan': obs.scans[0].astype(np.float32),
                'pose': obs.poses[0].astype(np.float32),
                'goal': obs.goals[0].astype(np.float32)}

    def _distance(self, obs) -> float:
        return float(np.hypot(*(obs.goals[0] - obs.poses[0, :2])))

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        options = options or {}
        episode_seed = options.get('episode_seed', seed)
        if episode_seed is None:
            episode_seed = training_seed(self.np_random)
        result = self.sim.reset(0, seed=episode_seed, world=options.get('world'),
                                start=options.get('start'), goal=options.get('goal'))
        self._obs = self.sim.observe()
        self._steps = 0
        self._trajectory = [self._obs.poses[0].copy()]
        info = {'episode_seed': result.seed, 'start': result.start, 'goal': result.goal,
                'world': result.world, 'distance': self._distance(self._obs)}
        return self._pack(self._obs), info

    def step(self, action):
        if self._obs is None:
            raise RuntimeError('call reset() before step()')
        action = np.asarray(action, dtype=float).reshape(2)
        before = self._distance(self._obs)
        self._obs = self.sim.step(action[None, :])
        self._steps += 1
        self._trajectory.append(self._obs.poses[0].copy())
        after = self._distance(self._obs)
        reached = after <= self.goal_tolerance
        collided = bool(self._obs.contact[0])
        reward = (before - after) - self.step_cost
        reward += self.goal_reward if reached else 0.0
        reward -= self.collision_penalty if collided else 0.0
        terminated = reached or collided
        truncated = (not terminated) and self._steps >= self.max_steps
        info = {'distance': after, 'goal_reached': reached, 'collision': collided,
                'clearance': float(self._obs.clearance[0]),
                'episode_time': self._steps * self.sim.config.control_period}
        return self._pack(self._obs), float(reward), terminated, truncated, info

    def render(self):
        from rl_nav_sim.render import render_episode
        arena = self.sim.arenas[0]
        return np.asarray(render_episode(
            arena.world, np.asarray(self._trajectory), self._obs.goals[0],
            self.sim.robot_cfg.radius, scan=self._obs.scans[0], lidar=self.sim.lidar_cfg,
            moving=arena.moving_circles()))


def register():
    """Register 'RlNavSim-v0' (this raw env) with gymnasium (idempotent); the agent's task is
    rl_nav_tools' 'RlNav-v0'."""
    if 'RlNavSim-v0' not in gym.registry:
        gym.register('RlNavSim-v0', entry_point='rl_nav_sim.gym_env:NavEnv')
