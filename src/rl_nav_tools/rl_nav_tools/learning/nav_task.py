"""The navigation task in one process, for benchmarks, learning tests and studies:
rl_nav_sim's simulator core with rl_nav_agent's own observation, reward and episode code
(the same core/episode.py the agent node runs), so figures measured here are about the
task the nodes learn over ROS, without the topics.

    env = NavTask(seed=0)
    obs = env.reset(seed=123)
    obs, reward, terminated, truncated, outcome = env.step(action)   # action in [-1, 1]^2

    env = NavTask(seed=0, plan_lookahead=1.5)   # the policy steered along a global plan
                                                # (planned on the map, as planner_node does)
    env = NavTask(seed=0, perturbation=PerturbationConfig(command_latency=1))  # a robot's
                                            # sensors and actuators (rl_nav_sim/perturbation.py)
    env = NavTask(core='kinematic_sim')     # kinematic_sim's core (kinematic_core.py)
    env = NavTask(seed=0, n_robots=8)       # several robots in one simulator, one step
    obs = env.reset_robot(i, seed=None)     # each robot's episode starts on its own
    obs, rewards, terminated, truncated, outcomes = env.step_all(actions)   # (8, 2)
"""

from __future__ import annotations

import math

import numpy as np

from rl_nav_agent.core.episode import Episode
from rl_nav_agent.core.observation import ObservationConfig
from rl_nav_agent.core.plan import GridPlanner, PlanFollower, path_field
from rl_nav_agent.core.scan_map import ScanMap
from rl_nav_agent.core.shield import scan_points
from rl_nav_agent.core.task import TaskConfig, action_to_command, shielded_command
from rl_nav_common.episodes import EVAL_SEED_BASE
from rl_nav_sim.environment.occupancy import occupancy_grid
from rl_nav_sim.kinematic.ray_lidar import RayLidarConfig
from rl_nav_sim.kinematic.simulator import KinematicConfig
from rl_nav_sim.perturbation import PerturbationConfig, Perturber
from rl_nav_tools.learning.collisions import collision_kind
from rl_nav_sim.physics.lidar import LidarConfig
from rl_nav_sim.physics.robot import RobotConfig
from rl_nav_sim.physics.simulator import SimConfig, Simulator
from rl_nav_tools.learning.kinematic_core import KinematicCore

MAP_RESOLUTION = 0.05       # sim_node's map_resolution default
REPLAN_STEPS = 10           # planner_node's replan_period default at the 0.1 s step
CORES = ('sim_node', 'kinematic_sim')
PLAN_SOURCES = ('map', 'scans')   # plans on the simulator's map, or on the robot's own scans


def make_core(core: str, world: str, n_robots: int, seed: int, robot: dict, lidar: dict):
    """The simulator core of that node, with these robot and lidar config fields changed."""
    if core == 'sim_node':
        return Simulator(world, n_robots, RobotConfig(**robot), LidarConfig(**lidar),
                         SimConfig(), seed=seed)
    if core == 'kinematic_sim':
        return KinematicCore(world, n_robots, seed, KinematicConfig(**robot),
                             RayLidarConfig(**lidar))
    raise ValueError(f'core must be one of {CORES}, got {core!r}')


class NavTask:
    def __init__(self, world: str = 'random_obstacles', seed: int = 0,
                 obs_cfg: ObservationConfig = ObservationConfig(),
                 task_cfg: TaskConfig = TaskConfig(), n_robots: int = 1,
                 plan_lookahead: float = 0.0, plan_source: str = 'map',
                 perturbation: PerturbationConfig = PerturbationConfig(),
                 core: str = 'sim_node', robot: dict | None = None, lidar: dict | None = None):
        """core: 'sim_node' (pymunk) or 'kinematic_sim'; robot, lidar: fields of that
        core's robot (footprint radius, top speed, ...) and lidar configs to change."""
        self.world = world
        self.sim = make_core(core, world, n_robots, seed, robot or {}, lidar or {})
        self.perturber = (Perturber(perturbation, n_robots, self.sim.config.control_period,
                                    np.random.default_rng([seed, 3]))
                          if perturbation.active() else None)
        if plan_source not in PLAN_SOURCES:
            raise ValueError(f'plan_source must be one of {PLAN_SOURCES}, got {plan_source!r}')
        self.plan_lookahead, self.plan_source = plan_lookahead, plan_source
        self.scan_maps = [None] * n_robots
        self.planners = [None] * n_robots
        self.followers = [PlanFollower(plan_lookahead, 10**18) for _ in range(n_robots)]
        self.n_robots = n_robots
        self.obs_cfg, self.task_cfg = obs_cfg, task_cfg
        self.episodes = [Episode(obs_cfg, task_cfg) for _ in range(n_robots)]
        self.rng = np.random.default_rng([seed, 11])
        self.lidar = self.sim.lidar_cfg
        self._last = [None] * n_robots
        self.trajectories = [[] for _ in range(n_robots)]
        self.transitions = [None] * n_robots    # each robot's last Transition (HER's poses)
        self._points = [np.zeros((0, 2))] * n_robots   # the last scan's points (the shield)
        self.steps = self.changed = 0    # steps taken, and those whose command the turn,
        #                                  evasion or the shield changed (all robots and episodes)
        self.observed = self.planned = 0   # observations made, and those steered along a plan

    act_dim = 2                 # (linear, angular) velocity commands in [-1, 1]

    @property
    def obs_dim(self) -> int:
        return self.obs_cfg.dim

    def hindsight_record(self, i: int = 0) -> tuple:
        """Robot i's last step as HER reads it (core/her.py's NavigationGoals): episode id,
        poses before and after, goal, observation and reward layouts."""
        tr = self.transitions[i]
        return (tr.episode_id, tr.pose, tr.next_pose, tr.goal, self.obs_cfg.layout,
                self.task_cfg.reward_layout)

    def evaluate(self, policy, episodes: int) -> dict:
        """core_training.evaluate of the policy in this task's world, observation and
        reward (a fresh task of its own: training's episodes are left alone)."""
        from rl_nav_tools.learning.core_training import evaluate
        return evaluate(policy, episodes, self.obs_cfg, self.world, self.task_cfg)

    @property
    def poses(self) -> list:
        """Robot 0's poses (x, y, yaw) this episode."""
        return self.trajectories[0]

    def _observe(self, o, i: int):
        ranges, pose = o.scans[i], tuple(float(v) for v in o.poses[i])
        if self.perturber is not None:           # what the robot's sensors report
            ranges = self.perturber.scan(i, ranges, self.lidar.angle_min,
                                         self.lidar.angle_increment)
            pose = self.perturber.odometry(i, pose, o.twists[i])[0]
        scan = {'ranges': ranges, 'angle_min': self.lidar.angle_min,
                'angle_increment': self.lidar.angle_increment,
                'range_min': self.lidar.range_min, 'range_max': self.lidar.range_max}
        if self.task_cfg.shield_radius > 0:
            self._points[i] = scan_points(ranges, self.lidar.angle_min,
                                          self.lidar.angle_increment, self.lidar.range_min,
                                          self.lidar.range_max)
        self.trajectories[i].append(pose)
        steer = None
        grid = self.scan_maps[i]
        if grid is not None:
            grid.cover(pose)
            grid.add(ranges, self.lidar.angle_min, self.lidar.angle_increment,
                     self.lidar.range_max, pose)
            if len(self.trajectories[i]) % REPLAN_STEPS == 1:
                points, _ = grid.plan(self.episodes[i].goal, pose, self.sim.robot_cfg.radius)
                self.followers[i].take(points, 0)
        if self.planners[i] is not None:
            if len(self.trajectories[i]) % REPLAN_STEPS == 1:
                self.followers[i].take(self.planners[i].plan(pose), 0)
        if self.plan_lookahead > 0:
            steer = self.followers[i].subgoal(pose, self.episodes[i].goal, 0)
        self.observed += 1
        self.planned += steer is not None
        obs, distance = self.episodes[i].observe(scan, pose, int(round(o.time * 1e9)), steer)
        return obs, distance, bool(o.contact[i])

    def reset_robot(self, i: int, seed: int | None = None) -> np.ndarray:
        """Start robot i's next episode (reset seed `seed`, else a training seed drawn)."""
        seed = int(self.rng.integers(0, EVAL_SEED_BASE)) if seed is None else seed
        result = self.sim.reset(i, seed=seed)
        if self.perturber is not None:
            self.perturber.reset(i, result.start)
        self.episodes[i].start(result.episode_id, result.goal, int(round(result.time * 1e9)))
        self.trajectories[i] = []
        if self.task_cfg.progress == 'path' or (self.plan_lookahead > 0
                                                and self.plan_source == 'map'):
            # the simulator's map, as agent_node and planner_node receive it
            cells, origin = occupancy_grid(self.sim.world_of(i), MAP_RESOLUTION)
        if self.task_cfg.progress == 'path':
            field = path_field(cells, origin, MAP_RESOLUTION, result.goal)
            self.episodes[i].use_path(None if field is None else field.path_distance)
        if self.plan_lookahead > 0 and self.plan_source == 'scans':
            self.scan_maps[i] = ScanMap.around(result.start, result.goal)
        elif self.plan_lookahead > 0:
            self.planners[i] = GridPlanner(cells, origin, MAP_RESOLUTION,
                                           self.sim.robot_cfg.radius)
            self.planners[i].set_goal(result.goal)
        obs, distance, _ = self._observe(self.sim.observe(), i)
        self._last[i] = (obs, distance)
        return obs

    def step_all(self, actions):
        """One simulator step for every robot: (obs (n, dim), rewards (n,), terminated (n,),
        truncated (n,), outcomes [n]). A robot whose episode ended stays where it is until
        reset_robot(i)."""
        actions = np.asarray(actions, np.float32).reshape(self.n_robots, 2)
        commands = np.zeros((self.n_robots, 2))
        for i, (obs, distance) in enumerate(self._last):
            episode = self.episodes[i]
            episode.act(obs, distance, actions[i], 0.0, math.nan, 0)
            action = np.clip(actions[i], -1.0, 1.0)
            commands[i] = shielded_command(self.task_cfg, action, self._points[i],
                                           episode.tracked, episode.scan, episode.turn)
            if (self.task_cfg.evasion_horizon > 0 or self.task_cfg.shield_radius > 0
                    or self.task_cfg.rotate_to_plan > 0):
                self.changed += bool(np.any(commands[i] != action_to_command(self.task_cfg,
                                                                             action)))
        self.steps += self.n_robots
        if self.perturber is None:
            o = self.sim.step(commands)
        else:
            o = self.sim.step(self.perturber.commands(commands), self.perturber.duration())
        out = ([], np.zeros(self.n_robots), np.zeros(self.n_robots, bool),
               np.zeros(self.n_robots, bool), [])
        for i in range(self.n_robots):
            nxt, distance, contact = self._observe(o, i)
            self.transitions[i], step = self.episodes[i].close_step(nxt, distance, contact)
            self._last[i] = (nxt, distance)
            out[0].append(nxt)
            out[1][i], out[2][i], out[3][i] = step.reward, step.terminated, step.truncated
            out[4].append(step.outcome)
        return np.stack(out[0]), out[1], out[2], out[3], out[4]

    def collision_kind(self, i: int = 0) -> str:
        """What robot i's collision was (collisions.py), by its true pose now and its
        speed over the step before the contact."""
        o = self.sim.observe()
        track = self.trajectories[i]
        before = track[-3:-1] if len(track) >= 3 else track[-2:]
        speed = (math.hypot(before[1][0] - before[0][0], before[1][1] - before[0][1])
                 / self.sim.config.control_period if len(before) == 2 else 0.0)
        return collision_kind(o.poses[i], speed, self.sim.moving_circles(i),
                              self.sim.robot_cfg.radius)

    def true_goal_distance(self, i: int = 0) -> float:
        """Robot i's distance to its goal by its true pose (its odometry may drift)."""
        x, y = self.sim.observe().poses[i][:2]
        goal = self.episodes[i].goal
        return math.hypot(goal[0] - x, goal[1] - y)

    def reset(self, seed: int | None = None) -> np.ndarray:
        return self.reset_robot(0, seed)

    def step(self, action):
        """step_all for a one-robot task: (obs, reward, terminated, truncated, outcome)."""
        obs, rewards, terminated, truncated, outcomes = self.step_all([action])
        return obs[0], float(rewards[0]), bool(terminated[0]), bool(truncated[0]), outcomes[0]
