"""KinematicSim: one unicycle robot, no physics engine; the second simulator of rl_nav.

A deliberately different model from Simulator (pymunk): it exists to show that the agent
depends on the simulator contract, not on rl_nav_sim's physics or sensor.

- Motion: the body velocity follows the command through a first-order lag (time constant
  `velocity_time_constant`) instead of acceleration limits. Each step the pose moves along
  the exact unicycle arc of the step's mean velocity (the lag's exact integral), so
  straight-line distances are exact and turns are exact once the lag has settled.
- Collisions: a bumper model, not a contact solver. The motion of each step is checked in
  sub-moves of at most `max_move` metres; at the first sub-move where the circular
  footprint would overlap an obstacle, the move is bisected to the contact point and the
  robot stops there (velocity zeroed, `contact` true). Nothing is ever pushed.
- Lidar: RayLidar (ray_lidar.py): 270 degrees, 216 beams, 6 m, 1 cm noise by default,
  against 360 / 360 / 3.5 m / none in rl_nav_sim.
- Worlds, start/goal sampling and episode seeds are rl_nav_sim's (world.py, sampling.py),
  so a seed gives the same room, start and goal in both simulators: policies can be
  evaluated on the same held-out episodes in either.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rl_nav_sim.environment.episode import ResetError, ResetResult
from rl_nav_sim.environment.sampling import (SamplingError, inside_convex,
                                             nearest_segment_distance, sample_start_goal,
                                             training_seed)
from rl_nav_sim.environment.world import World, WorldError, resolve_world
from rl_nav_sim.kinematic.ray_lidar import RayLidar, RayLidarConfig


@dataclass(frozen=True)
class KinematicConfig:
    control_period: float = 0.1           # s of sim time per step
    radius: float = 0.18                  # m, circular footprint
    max_linear_velocity: float = 0.5      # m/s (|v|)
    max_angular_velocity: float = 2.0     # rad/s (|w|)
    velocity_time_constant: float = 0.05  # s, first-order lag of the body velocity
    max_move: float = 0.02                # m, collision-check resolution along a step
    start_clearance: float = 0.35         # m, free space around sampled start and goal
    min_start_goal_distance: float = 2.0  # m
    max_start_goal_distance: float = math.inf

    def __post_init__(self):
        for name in ('control_period', 'radius', 'max_linear_velocity',
                     'max_angular_velocity', 'max_move'):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f'{name} must be a finite number > 0, got {value!r}')
        if not (math.isfinite(self.velocity_time_constant)
                and self.velocity_time_constant >= 0):
            raise ValueError('velocity_time_constant must be a finite number >= 0, got '
                             f'{self.velocity_time_constant!r}')
        if self.max_move >= self.radius:
            raise ValueError(f'max_move ({self.max_move} m) must be smaller than the robot '
                             f'radius ({self.radius} m), or a step could jump into an obstacle')
        if self.min_start_goal_distance > self.max_start_goal_distance:
            raise ValueError('min_start_goal_distance > max_start_goal_distance')


@dataclass
class KinematicObservation:
    time: float              # s, sim time
    step: int                # steps since the simulator started
    scan: np.ndarray         # (beams,) float32 REP-117 ranges
    pose: tuple              # x, y, theta in the world (= odom) frame
    twist: tuple             # v (m/s), w (rad/s) in base_link
    contact: bool            # the bumper fired during this step (or the robot overlaps)
    goal: tuple              # x, y


def moving_position(path: np.ndarray, speed: float, t: float) -> np.ndarray:
    """Position at time t of a point going back and forth along `path` at `speed`."""
    legs = np.linalg.norm(np.diff(path, axis=0), axis=1)
    total = float(legs.sum())
    if total <= 0 or speed <= 0:
        return path[0].copy()
    s = (speed * t) % (2 * total)
    if s > total:                      # on the way back
        s = 2 * total - s
    for k, leg in enumerate(legs):
        if s <= leg or k == len(legs) - 1:
            f = min(s / leg, 1.0) if leg > 0 else 0.0
            return path[k] + f * (path[k + 1] - path[k])
        s -= leg
    return path[-1].copy()


def arc(pose, v: float, w: float, dt: float) -> tuple[float, float, float]:
    """Exact unicycle motion from pose (x, y, theta) at constant (v, w) for dt seconds."""
    x, y, theta = pose
    if abs(w) < 1e-9:
        return x + v * dt * math.cos(theta), y + v * dt * math.sin(theta), theta
    r = v / w
    theta2 = theta + w * dt
    return (x + r * (math.sin(theta2) - math.sin(theta)),
            y - r * (math.cos(theta2) - math.cos(theta)),
            math.atan2(math.sin(theta2), math.cos(theta2)))


class KinematicSim:
    def __init__(self, world: str | World = 'random_obstacles',
                 config: KinematicConfig = KinematicConfig(),
                 lidar: RayLidarConfig = RayLidarConfig(), seed: int = 0):
        self.config, self.lidar_cfg = config, lidar
        self.rng = np.random.default_rng(seed)
        self.lidar = RayLidar(lidar, np.random.default_rng([seed, 2]))
        self._world_spec = world
        self.step_count = 0
        self.episode_id = -1
        self.pose = (0.0, 0.0, 0.0)
        self.velocity = (0.0, 0.0)
        self.goal = (0.0, 0.0)
        self.contact = False
        self._episode_start_time = 0.0
        self._set_world(self._make_world(world, training_seed(self.rng)))
        self.reset()

    @property
    def time(self) -> float:
        return self.step_count * self.config.control_period

    # ---- geometry -------------------------------------------------------------------
    def _make_world(self, spec, seed: int) -> World:
        return spec if isinstance(spec, World) else resolve_world(spec, seed=seed)

    def _set_world(self, world: World):
        self.world = world
        self._segments = world.segments()
        self._polygons = world.polygons()
        self._circles = world.circles()
        self._movers = [(np.asarray(m.waypoints, dtype=float), m.speed, m.radius)
                        for m in world.moving]

    def moving_circles(self) -> np.ndarray:
        """(M, 3) x, y, r of the moving obstacles where they are at this step."""
        return self.circles_now()[len(self._circles):]

    def circles_now(self) -> np.ndarray:
        """Static circles plus the moving obstacles where they are at this step."""
        if not self._movers:
            return self._circles
        t = self.time - self._episode_start_time
        moving = [(*moving_position(p, s, t), r) for p, s, r in self._movers]
        return np.vstack([self._circles, np.asarray(moving, dtype=float)])

    def clearance(self, points, circles=None, interiors: bool = True) -> np.ndarray:
        """(P,) distance from each centre point to the nearest surface (0 inside one).

        interiors=False skips the inside-polygon test: enough for a footprint that moves
        continuously in steps shorter than its radius (it meets an edge before it could
        be inside), and several times cheaper.
        """
        pts = np.atleast_2d(np.asarray(points, dtype=float))
        best = np.full(len(pts), np.inf)
        if len(self._segments):
            best = np.minimum(best, nearest_segment_distance(pts, self._segments))
        if interiors:
            for poly in self._polygons:
                best[inside_convex(pts, poly)] = 0.0
        circles = self.circles_now() if circles is None else circles
        if len(circles):
            d = np.linalg.norm(pts[:, None, :] - circles[None, :, :2], axis=-1) - circles[:, 2]
            best = np.minimum(best, np.maximum(d, 0.0).min(axis=1))
        sx, sy = self.world.size
        outside = (pts[:, 0] < 0) | (pts[:, 0] > sx) | (pts[:, 1] < 0) | (pts[:, 1] > sy)
        best[outside] = 0.0
        return best

    # ---- episodes -------------------------------------------------------------------
    def reset(self, seed: int | None = None, world: str | None = None, start=None,
              goal=None) -> ResetResult:
        """New episode; procedural worlds are regenerated from seed. """
        seed = training_seed(self.rng) if seed is None else int(seed)
        try:
            new_world = self._make_world(world or self._world_spec, seed)
        except WorldError as exc:
            raise ResetError(str(exc)) from exc
        cfg = self.config
        try:
            sg = sample_start_goal(new_world, np.random.default_rng([seed, 0]),
                                   cfg.start_clearance, cfg.min_start_goal_distance,
                                   cfg.max_start_goal_distance)
        except SamplingError as exc:
            raise ResetError(str(exc)) from exc
        s = tuple(float(v) for v in (start if start is not None else sg.start))
        g = tuple(float(v) for v in (goal if goal is not None else sg.goal))
        if len(s) != 3 or len(g) != 2 or not all(map(math.isfinite, s + g)):
            raise ResetError(f'start must be (x, y, theta) and goal (x, y), finite; got '
                             f'{s}, {g}')
        previous = self.world
        self._set_world(new_world)
        self._episode_start_time = self.time
        if start is not None and self.clearance([s[:2]])[0] < cfg.radius:
            self._set_world(previous)
            raise ResetError(f'start {s[:2]} is inside or within {cfg.radius} m of an '
                             'obstacle')
        if world:
            self._world_spec = world
        self.pose, self.goal = s, g
        self.velocity = (0.0, 0.0)
        self.contact = False
        self.episode_id += 1
        return ResetResult(self.episode_id, seed, s, g, self.time, new_world.name)

    # ---- stepping -------------------------------------------------------------------
    def step(self, v_cmd: float, w_cmd: float,
             duration: float | None = None) -> KinematicObservation:
        """One control period under command (v m/s, w rad/s); non-finite stops the robot.
        duration: the robot moves this long instead (a jittered period, perturbation.py);
        the clock still advances one control period."""
        cfg = self.config
        if not (math.isfinite(v_cmd) and math.isfinite(w_cmd)):
            v_cmd = w_cmd = 0.0
        v_cmd = min(max(v_cmd, -cfg.max_linear_velocity), cfg.max_linear_velocity)
        w_cmd = min(max(w_cmd, -cfg.max_angular_velocity), cfg.max_angular_velocity)
        dt = cfg.control_period if duration is None else duration
        keep = math.exp(-dt / cfg.velocity_time_constant) if cfg.velocity_time_constant else 0
        v = v_cmd + (self.velocity[0] - v_cmd) * keep
        w = w_cmd + (self.velocity[1] - w_cmd) * keep
        # average velocity over the step (the lag's exact integral), then the exact arc
        tau = cfg.velocity_time_constant
        frac = (1 - keep) * tau / dt if tau else 1.0
        v_avg = v_cmd + (self.velocity[0] - v_cmd) * frac
        w_avg = w_cmd + (self.velocity[1] - w_cmd) * frac
        self.step_count += 1
        circles = self.circles_now()
        self.pose, bumped = self._move(self.pose, v_avg, w_avg, dt, circles)
        overlap = self._gap([self.pose[:2]], circles)[0] < cfg.radius - 1e-6
        self.contact = bumped or bool(overlap)
        self.velocity = (0.0, 0.0) if bumped else (v, w)
        return self.observe(circles)

    def _gap(self, points, circles) -> np.ndarray:
        return self.clearance(points, circles, interiors=False)

    def _move(self, pose, v, w, dt, circles):
        """Pose after moving along the arc, stopped at the first contact; (pose, bumped)."""
        radius = self.config.radius
        n = max(1, math.ceil(abs(v) * dt / self.config.max_move))
        fractions = np.arange(1, n + 1) / n
        poses = [arc(pose, v, w, dt * f) for f in fractions]
        free = self._gap([p[:2] for p in poses], circles) >= radius
        if free.all():
            return poses[-1], False
        k = int(np.argmin(free))            # first sub-move that would overlap
        if v == 0.0:                        # turning in place never moves the footprint
            return poses[-1], False
        lo = fractions[k - 1] if k > 0 else 0.0
        hi = fractions[k]
        start_free = self._gap([pose[:2]], circles)[0] >= radius
        if not start_free and k == 0:
            # already overlapping (a moving obstacle ran into us): allow moves that open
            # the gap, block the others
            after = self._gap([poses[0][:2]], circles)[0]
            before = self._gap([pose[:2]], circles)[0]
            return (poses[-1], False) if after > before else (pose, True)
        for _ in range(12):                 # bisect to the contact point (< 0.01 mm)
            mid = 0.5 * (lo + hi)
            if self._gap([arc(pose, v, w, dt * mid)[:2]], circles)[0] >= radius:
                lo = mid
            else:
                hi = mid
        return arc(pose, v, w, dt * lo), True

    def observe(self, circles=None) -> KinematicObservation:
        circles = self.circles_now() if circles is None else circles
        scan = self.lidar.scan(self.pose, self._segments, circles)
        return KinematicObservation(self.time, self.step_count, scan, self.pose,
                                    self.velocity, self.contact, self.goal)
