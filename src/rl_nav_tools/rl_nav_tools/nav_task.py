"""The navigation task in one process, for benchmarks, learning tests and studies:
rl_nav_sim's simulator core with rl_nav_agent's own observation, reward and episode code
(the same core/episode.py the agent node runs), so figures measured here are about the
task the nodes learn over ROS, without the topics.

    env = NavTask(seed=0)
    obs = env.reset(seed=123)
    obs, reward, terminated, truncated, outcome = env.step(action)   # action in [-1, 1]^2

    env = NavTask(seed=0, n_robots=8)       # several robots in one simulator, one step
    obs = env.reset_robot(i, seed=None)     # each robot's episode starts on its own
    obs, rewards, terminated, truncated, outcomes = env.step_all(actions)   # (8, 2)

progress='path' (a training-only experiment, benchmarks/sample_efficiency.py --progress):
the reward's progress term measures progress along the shortest collision-free path on the
world's map (CostToGo.potential, the expert's field) instead of the straight-line goal
distance. It is potential-based shaping (Ng et al. 1999): the sum over an episode does not
depend on the path, but a detour around an obstacle earns progress step by step instead
of losing it. The policy's inputs stay mapless; only the reward uses the map, as the
demonstrations do. The agent node cannot compute it (it has no map). The field prices
clearance as the expert's does (a step near obstacles costs up to 4x its length);
progress='shortest' is the same with the path's length alone.

labels=True: each robot also has the map-aware expert (expert.py) planned for its episode,
and `expert_action(i)` gives the expert's action at robot i's present pose: the labels of
the learner's expert-label loss (algorithms/expert_labels.py); training only.
"""

from __future__ import annotations

import math

import numpy as np

from rl_nav_agent.core.episode import Episode
from rl_nav_agent.core.observation import ObservationConfig
from rl_nav_agent.core.shield import scan_points
from rl_nav_agent.core.task import TaskConfig, shielded_command
from rl_nav_common.episodes import EVAL_SEED_BASE
from rl_nav_sim.environment.planning import CostToGo
from rl_nav_sim.physics.simulator import Simulator

PROGRESS = ('straight', 'path', 'shortest')


class NavTask:
    def __init__(self, world: str = 'random_obstacles', seed: int = 0,
                 obs_cfg: ObservationConfig = ObservationConfig(),
                 task_cfg: TaskConfig = TaskConfig(), n_robots: int = 1,
                 progress: str = 'straight', labels: bool = False):
        if progress not in PROGRESS:
            raise ValueError(f'progress must be one of {PROGRESS}, got {progress!r}')
        if progress != 'straight' and task_cfg.reward != 'dense':
            raise ValueError(f"progress {progress!r} replaces the dense reward's progress "
                             f"term; the {task_cfg.reward!r} reward has none")
        self.progress = progress
        self.fields = [None] * n_robots        # progress other than straight: CostToGo
        self.experts = None
        if labels:
            from rl_nav_tools.expert import Expert   # expert.py imports this package's peers
            self.experts = [Expert(task_cfg) for _ in range(n_robots)]
        self.sim = Simulator(world, n_robots, seed=seed)
        self.n_robots = n_robots
        self.obs_cfg, self.task_cfg = obs_cfg, task_cfg
        self.episodes = [Episode(obs_cfg, task_cfg) for _ in range(n_robots)]
        self.rng = np.random.default_rng([seed, 11])
        self.lidar = self.sim.lidar_cfg
        self._last = [None] * n_robots
        self.trajectories = [[] for _ in range(n_robots)]
        self.transitions = [None] * n_robots    # each robot's last Transition (HER's poses)
        self._points = [np.zeros((0, 2))] * n_robots   # the last scan's points (the shield)

    @property
    def obs_dim(self) -> int:
        return self.obs_cfg.dim

    @property
    def poses(self) -> list:
        """Robot 0's poses (x, y, yaw) this episode."""
        return self.trajectories[0]

    def _observe(self, o, i: int):
        scan = {'ranges': o.scans[i], 'angle_min': self.lidar.angle_min,
                'angle_increment': self.lidar.angle_increment,
                'range_min': self.lidar.range_min, 'range_max': self.lidar.range_max}
        pose = tuple(float(v) for v in o.poses[i])
        if self.task_cfg.shield_radius > 0:
            self._points[i] = scan_points(o.scans[i], self.lidar.angle_min,
                                          self.lidar.angle_increment, self.lidar.range_min,
                                          self.lidar.range_max)
        self.trajectories[i].append(pose)
        obs, distance = self.episodes[i].observe(scan, pose, int(round(o.time * 1e9)))
        return obs, distance, bool(o.contact[i])

    def reset_robot(self, i: int, seed: int | None = None) -> np.ndarray:
        """Start robot i's next episode (reset seed `seed`, else a training seed drawn)."""
        seed = int(self.rng.integers(0, EVAL_SEED_BASE)) if seed is None else seed
        result = self.sim.reset(i, seed=seed)
        self.episodes[i].start(result.episode_id, result.goal, int(round(result.time * 1e9)))
        self.trajectories[i] = []
        if self.experts is not None:
            self.experts[i].plan(self.sim.arenas[i].world, self.sim.goals[i],
                                 self.sim.robot_cfg.radius)
        if self.progress != 'straight':
            self.fields[i] = CostToGo(self.sim.arenas[i].world, self.sim.goals[i],
                                      self.sim.robot_cfg.radius,
                                      clearance_weight=3.0 if self.progress == 'path' else 0.0)
        obs, distance, _ = self._observe(self.sim.observe(), i)
        self._last[i] = (obs, distance)
        return obs

    def expert_action(self, i: int = 0) -> np.ndarray:
        """The expert's action for robot i at its present pose (labels=True)."""
        if self.experts is None:
            raise RuntimeError('expert_action needs NavTask(labels=True)')
        return self.experts[i].act(self.trajectories[i][-1])

    def step_all(self, actions):
        """One simulator step for every robot: (obs (n, dim), rewards (n,), terminated (n,),
        truncated (n,), outcomes [n]). A robot whose episode ended stays where it is until
        reset_robot(i)."""
        actions = np.asarray(actions, np.float32).reshape(self.n_robots, 2)
        commands = np.zeros((self.n_robots, 2))
        for i, (obs, distance) in enumerate(self._last):
            self.episodes[i].act(obs, distance, actions[i], 0.0, math.nan, 0)
            v, w, cut = shielded_command(self.task_cfg, np.clip(actions[i], -1.0, 1.0),
                                         self._points[i])
            commands[i] = v, w
            self.episodes[i].shielded(cut)
        o = self.sim.step(commands)
        out = ([], np.zeros(self.n_robots), np.zeros(self.n_robots, bool),
               np.zeros(self.n_robots, bool), [])
        for i in range(self.n_robots):
            before = self._last[i][1]
            nxt, distance, contact = self._observe(o, i)
            self.transitions[i], step = self.episodes[i].close_step(nxt, distance, contact)
            self._last[i] = (nxt, distance)
            out[0].append(nxt)
            reward = step.reward
            if self.progress != 'straight':   # the straight-line progress replaced
                reward += self._path_progress(i) - self.task_cfg.progress_weight * (
                    before - distance)
            out[1][i], out[2][i], out[3][i] = reward, step.terminated, step.truncated
            out[4].append(step.outcome)
        return np.stack(out[0]), out[1], out[2], out[3], out[4]

    def _path_progress(self, i: int) -> float:
        """progress_weight times the fall of the path potential over the last step (0 where
        the potential is not finite: the robot inside the field's margin)."""
        field, poses = self.fields[i], self.trajectories[i]
        before, after = field.potential(poses[-2][:2]), field.potential(poses[-1][:2])
        if not (math.isfinite(before) and math.isfinite(after)):
            return 0.0
        return self.task_cfg.progress_weight * (before - after)

    def reset(self, seed: int | None = None) -> np.ndarray:
        return self.reset_robot(0, seed)

    def step(self, action):
        """step_all for a one-robot task: (obs, reward, terminated, truncated, outcome)."""
        obs, rewards, terminated, truncated, outcomes = self.step_all([action])
        return obs[0], float(rewards[0]), bool(terminated[0]), bool(truncated[0]), outcomes[0]
