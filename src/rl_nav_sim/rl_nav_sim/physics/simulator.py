"""Simulator: robots in one or several arenas, stepped together; scans, poses, contacts.

The pure core behind sim_node and the gymnasium env (no ROS imports). Time advances only
in step(), by exactly one control period; the node turns it into /clock.

    sim = Simulator('random_obstacles', n_robots=2)
    for i in range(2):
        sim.reset(i, seed=7 + i)
    obs = sim.step([[0.3, 0.0], [0.2, 0.5]])   # (v m/s, w rad/s) per robot
    obs.scans.shape == (2, 360)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pymunk

from rl_nav_sim.environment.episode import ResetError, ResetResult  # noqa: F401 (re-exported)
from rl_nav_sim.environment.sampling import (SamplingError, clearance, sample_start_goal,
                                             training_seed)
from rl_nav_sim.environment.world import World, WorldError, resolve_world
from rl_nav_sim.physics.arena import Arena
from rl_nav_sim.physics.lidar import Lidar, LidarConfig
from rl_nav_sim.physics.robot import RobotConfig, accelerate, clamp_command


@dataclass(frozen=True)
class SimConfig:
    control_period: float = 0.1        # s of sim time per step
    substeps: int = 2                  # physics substeps per step
    shared_arena: bool = False         # all robots in one world (they see each other)
    start_clearance: float = 0.35      # m, free space around start and goal centres
    min_start_goal_distance: float = 2.0   # m
    max_start_goal_distance: float = math.inf

    def __post_init__(self):
        if not (self.control_period > 0 and math.isfinite(self.control_period)):
            raise ValueError(f'control_period must be > 0, got {self.control_period}')
        if self.substeps < 1:
            raise ValueError(f'substeps must be >= 1, got {self.substeps}')
        if self.min_start_goal_distance > self.max_start_goal_distance:
            raise ValueError('min_start_goal_distance > max_start_goal_distance')


@dataclass
class Observation:
    time: float                  # s, sim time of this observation
    step: int                    # steps since the simulator started
    scans: np.ndarray            # (R, beams) ranges, m, REP-117
    poses: np.ndarray            # (R, 3) x, y, theta in the world (= odom) frame
    twists: np.ndarray           # (R, 2) actual v (m/s), w (rad/s) in base_link
    contact: np.ndarray          # (R,) bool, touching something during this step
    contact_count: np.ndarray    # (R,) steps in contact since the robot's last reset
    clearance: np.ndarray        # (R,) m from the robot outline to the nearest obstacle
    goals: np.ndarray            # (R, 2) goal positions, world frame


class Simulator:
    def __init__(self, world: str | World = 'random_obstacles', n_robots: int = 1,
                 robot: RobotConfig = RobotConfig(), lidar: LidarConfig = LidarConfig(),
                 config: SimConfig = SimConfig(), seed: int = 0):
        if n_robots < 1:
            raise ValueError(f'n_robots must be >= 1, got {n_robots}')
        self.n = n_robots
        self.robot_cfg, self.lidar_cfg, self.config = robot, lidar, config
        self.rng = np.random.default_rng(seed)
        self.lidar = Lidar(lidar, np.random.default_rng([seed, 1]))
        self._world_spec = world
        first = self._make_world(world, seed=training_seed(self.rng))
        if config.shared_arena:
            self.arenas = [Arena(first, robot, list(range(n_robots)))]
        else:
            self.arenas = [Arena(first if i == 0 else self._make_world(
                world, seed=training_seed(self.rng)), robot, [i]) for i in range(n_robots)]
        self.arena_of = np.zeros(n_robots, dtype=np.int64)
        self.slot_of = np.zeros(n_robots, dtype=np.int64)
        for a, arena in enumerate(self.arenas):
            for j, rid in enumerate(arena.robot_ids):
                self.arena_of[rid], self.slot_of[rid] = a, j
        self._drive_state = [(0.0, 0.0)] * n_robots     # wheels' current v, w per robot
        # robot ids in the order of the arenas' concatenated per-robot arrays -> robot order
        self._arena_order = np.argsort(np.concatenate([a.robot_ids for a in self.arenas]))
        self.goals = np.zeros((n_robots, 2))
        self.episode_ids = np.full(n_robots, -1, dtype=np.int64)
        self.contact_count = np.zeros(n_robots, dtype=np.int64)
        self.step_count = 0
        self._last_contact = np.zeros(n_robots, dtype=bool)
        self._static_cache = None
        for i in range(n_robots):
            self.reset(i, seed=training_seed(self.rng))

    @property
    def time(self) -> float:
        return self.step_count * self.config.control_period

    # ---- worlds ---------------------------------------------------------------------
    def world_of(self, i: int) -> World:
        """The world robot i is in now."""
        return self.arenas[self.arena_of[i]].world

    def _make_world(self, spec, seed: int) -> World:
        if isinstance(spec, World):
            return spec
        return resolve_world(spec, seed=seed)

    def _static_geometry(self):
        """Concatenated static segments/circles of all arenas with their owner arena."""
        if self._static_cache is None:
            segs = [a.segments for a in self.arenas]
            circ = [a.circles for a in self.arenas]
            self._static_cache = (
                np.vstack(segs),
                np.concatenate([np.full(len(s), k) for k, s in enumerate(segs)]),
                np.vstack(circ),
                np.concatenate([np.full(len(c), k) for k, c in enumerate(circ)]))
        return self._static_cache

    # ---- episodes -------------------------------------------------------------------
    def reset(self, i: int, seed: int | None = None, world: str | None = None,
              start=None, goal=None) -> ResetResult:
        """New episode for robot i. Procedural worlds are regenerated from seed."""
        if not 0 <= i < self.n:
            raise ResetError(f'no robot {i} (this simulator has {self.n})')
        seed = training_seed(self.rng) if seed is None else int(seed)
        arena = self.arenas[self.arena_of[i]]
        j = int(self.slot_of[i])
        shared = len(arena.robot_ids) > 1
        if world and shared:
            raise ResetError('cannot change the world of a shared arena for one robot')
        if not shared:   # a fresh world per episode: procedural ones differ per seed
            try:
                arena.set_world(self._make_world(world or self._world_spec, seed))
            except WorldError as exc:
                raise ResetError(str(exc)) from exc
            self._static_cache = None
            if world:
                self._world_spec = world
        rng = np.random.default_rng([seed, i])
        cfg = self.config
        others = [k for k in range(len(arena.robot_ids)) if k != j]
        radius = self.robot_cfg.radius
        for _ in range(50):
            try:
                sg = sample_start_goal(arena.world, rng, cfg.start_clearance,
                                       cfg.min_start_goal_distance, cfg.max_start_goal_distance)
            except SamplingError as exc:
                raise ResetError(str(exc)) from exc
            s = (start if start is not None else sg.start)
            g = (goal if goal is not None else sg.goal)
            near = [arena.bodies[k].position for k in others]
            if all(math.hypot(s[0] - p[0], s[1] - p[1]) > 2.5 * radius for p in near):
                break
        else:
            raise ResetError('no start pose free of the other robots in the shared arena')
        s = tuple(float(v) for v in s)
        g = tuple(float(v) for v in g)
        if len(s) != 3 or len(g) != 2 or not all(map(math.isfinite, s + g)):
            raise ResetError(f'start must be (x, y, theta) and goal (x, y), finite; got {s}, {g}')
        if start is not None and clearance(arena.world, np.array([s[:2]]))[0] < radius:
            raise ResetError(f'start {s[:2]} is inside or within {radius} m of an obstacle')
        arena.place(j, s)
        self.goals[i] = g
        self._drive_state[i] = (0.0, 0.0)
        self.contact_count[i] = 0
        self._last_contact[i] = False
        self.episode_ids[i] += 1
        return ResetResult(int(self.episode_ids[i]), seed, s, g, self.time, arena.world.name)

    # ---- stepping -------------------------------------------------------------------
    def step(self, commands, duration: float | None = None) -> Observation:
        """Advance one control period with commands (R, 2): v (m/s), w (rad/s) per robot.

        Non-finite commands stop their robot (the node warns about them); others are
        clamped to the robot's limits and reached under its acceleration limits.
        duration: the physics runs this long instead (a jittered period, perturbation.py);
        the clock still advances one control period.
        """
        cmd = np.asarray(commands, dtype=float).reshape(self.n, 2).tolist()
        cfg = self.robot_cfg
        targets = []
        for v, w in cmd:   # plain floats: a handful of robots, cheaper than numpy
            if not (math.isfinite(v) and math.isfinite(w)):
                v = w = 0.0
            targets.append(clamp_command(cfg, v, w))
        dt = (self.config.control_period if duration is None else duration) / \
            self.config.substeps
        state = self._drive_state
        for arena in self.arenas:
            arena.touching[:] = False
        for _ in range(self.config.substeps):
            for i, (vt, wt) in enumerate(targets):
                state[i] = accelerate(cfg, state[i][0], state[i][1], vt, wt, dt)
            for arena in self.arenas:
                arena.substep([state[i] for i in arena.robot_ids], dt)
        self.step_count += 1
        if len(self.arenas) == 1:
            contact = self.arenas[0].touching.copy()
        else:
            contact = np.concatenate([a.touching for a in self.arenas])[self._arena_order]
        self._last_contact = contact
        self.contact_count += contact
        return self.observe()

    def moving_circles(self, i: int) -> np.ndarray:
        """(M, 3) x, y, r of the moving obstacles in robot i's arena, now."""
        return self.arenas[self.arena_of[i]].moving_circles()

    def observe(self) -> Observation:
        """The current state of every robot, with a fresh scan."""
        poses = np.empty((self.n, 3))
        twists = np.empty((self.n, 2))
        for arena in self.arenas:
            poses[arena.robot_ids] = arena.poses()
            twists[arena.robot_ids] = arena.body_twists()
        segs, seg_owner, circ, circ_owner = self._static_geometry()
        dyn = [circ]
        owners = [circ_owner]
        exclude = [np.full(len(circ), -1)]
        for k, arena in enumerate(self.arenas):
            if arena.movers:
                mc = arena.moving_circles()
                dyn.append(mc)
                owners.append(np.full(len(mc), k))
                exclude.append(np.full(len(mc), -1))
            if len(arena.robot_ids) > 1:   # robots see each other in a shared arena
                ids = arena.robot_ids
                dyn.append(np.column_stack([poses[ids, :2],
                                            np.full(len(ids), self.robot_cfg.radius)]))
                owners.append(np.full(len(ids), k))
                exclude.append(np.asarray(ids))
        circles = np.vstack(dyn) if len(dyn) > 1 else circ
        many = len(self.arenas) > 1
        scans = self.lidar.cast(
            poses[:, :2], poses[:, 2], segs, seg_owner if many else None, circles,
            np.concatenate(owners) if many else None,
            np.concatenate(exclude) if len(dyn) > 1 else None,
            self.arena_of if many else None)
        return Observation(self.time, self.step_count, scans, poses, twists,
                           self._last_contact.copy(), self.contact_count.copy(),
                           self._clearance(poses), self.goals.copy())

    def _clearance(self, poses) -> np.ndarray:
        out = np.empty(self.n)
        cap = self.lidar_cfg.range_max
        for i in range(self.n):
            arena = self.arenas[self.arena_of[i]]
            j = int(self.slot_of[i])
            info = arena.space.point_query_nearest(
                (poses[i, 0], poses[i, 1]), cap + self.robot_cfg.radius,
                pymunk.ShapeFilter(group=j + 1))
            out[i] = (max(info.distance - self.robot_cfg.radius, 0.0) if info is not None
                      else math.inf)
        return out
