"""What a robot's sensors and actuators do that the clean simulators do not: the
perturbations both simulator nodes (sim_base.py) and the in-process task (nav_task.py)
apply between the simulator core and what the agent receives or sends. Every one is off
by default.

    p = Perturber(PerturbationConfig(command_latency=1, lidar_dropout=0.05), n_robots=1,
                  period=0.1, rng=np.random.default_rng(0))
    p.reset(i, pose)                         # at each episode start (randomise_perturbations:
    #                                          the episode's levels are drawn here)
    applied = p.commands(commands)           # (n, 2) v, w -> what the wheels get this step
    dt = p.duration()                        # how long this step really lasts, s
    ranges = p.scan(i, ranges, angle_min, angle_increment)   # what the lidar reports
    pose, twist = p.odometry(i, pose, twist)                 # what odometry reports

The lidar's other deviations (beam count, field of view, maximum range, Gaussian range
noise) and the robot's (footprint, top speed) are the simulators' own parameters.
"""

from __future__ import annotations

import collections
import dataclasses
import math
from dataclasses import dataclass

import numpy as np


SIGNED = ('lidar_yaw_error', 'lidar_offset_error', 'odom_drift_heading', 'odom_drift_scale')


@dataclass(frozen=True)
class PerturbationConfig:
    lidar_noise_fraction: float = 0.0   # range noise std per m of range (Gaussian)
    lidar_dropout: float = 0.0          # fraction of beams lost: NaN, +inf or 0, a third each
    lidar_yaw_error: float = 0.0        # rad: beams point this far off their stated angles
    lidar_offset_error: tuple = (0.0, 0.0)   # m: the lidar sits this far (ahead, left)
    #                                          from where the frames say
    command_latency: int = 0            # steps a command waits before the wheels get it
    period_jitter: float = 0.0          # a step lasts control_period x U(1 - j, 1 + j)
    odom_lag: int = 0                   # steps odometry's values are older than the scan
    acceleration_limit: float = 0.0     # m/s^2 on the linear velocity the wheels get (0: none)
    wheel_slip: float = 0.0             # each step the wheels give v, w x U(1 - slip, 1)
    odom_drift_heading: float = 0.0     # rad of odometry heading error per m travelled
    odom_drift_scale: float = 0.0       # odometry's distance = the true one x (1 + scale)
    randomise_perturbations: bool = False   # domain randomisation: each episode draws each
    #                                         level between none and the value above

    def drawn(self, rng: np.random.Generator) -> 'PerturbationConfig':
        """One episode's levels under domain randomisation: each perturbation at u x its
        value, u ~ U(0, 1) drawn for each (U(-1, 1) for the signed mounting and drift
        errors, so either sign comes); whole steps for the latencies; an acceleration limit
        of value / u (none as u -> 0). period_jitter is drawn afresh every step anyway and
        stays as it is."""
        levels = {}
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if f.name in ('randomise_perturbations', 'period_jitter') or not any(
                    np.atleast_1d(value)):
                continue
            if f.name in ('command_latency', 'odom_lag'):
                levels[f.name] = int(rng.integers(0, int(value) + 1))
            elif f.name == 'acceleration_limit':
                levels[f.name] = value / max(float(rng.uniform(0.0, 1.0)), 1e-3)
            elif f.name in SIGNED:
                u = rng.uniform(-1.0, 1.0, np.shape(value))
                levels[f.name] = tuple(u * value) if isinstance(value, tuple) else float(u * value)
            else:
                levels[f.name] = float(rng.uniform(0.0, 1.0)) * value
        return dataclasses.replace(self, **levels)

    def __post_init__(self):
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            values = value if isinstance(value, tuple) else (value,)
            if not all(isinstance(v, (int, float)) and math.isfinite(v) for v in values):
                raise ValueError(f'perturbation {f.name} must be finite, got {value!r}')
        if len(self.lidar_offset_error) != 2:
            raise ValueError(f'lidar_offset_error is (ahead, left), got '
                             f'{self.lidar_offset_error!r}')
        for name in ('lidar_noise_fraction', 'command_latency', 'period_jitter', 'odom_lag',
                     'acceleration_limit'):
            if getattr(self, name) < 0:
                raise ValueError(f'perturbation {name} must be >= 0, got {getattr(self, name)}')
        for name in ('lidar_dropout', 'wheel_slip'):
            if not 0 <= getattr(self, name) <= 1:
                raise ValueError(f'perturbation {name} must be in [0, 1], got '
                                 f'{getattr(self, name)}')
        if not self.period_jitter < 1:
            raise ValueError(f'period_jitter must be < 1, got {self.period_jitter}')

    @classmethod
    def from_values(cls, values: dict) -> 'PerturbationConfig':
        """From parameter values of the same names (others ignored; lists become tuples)."""
        return cls(**{f.name: tuple(values[f.name]) if isinstance(values[f.name], list)
                      else values[f.name] for f in dataclasses.fields(cls) if f.name in values})

    def active(self) -> dict:
        """The perturbations that are on, {name: value} (for summary.json)."""
        clean = PerturbationConfig()
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)
                if getattr(self, f.name) != getattr(clean, f.name)}


class Perturber:
    def __init__(self, cfg: PerturbationConfig, n_robots: int, period: float,
                 rng: np.random.Generator):
        self.cfg, self.n, self.period, self.rng = cfg, n_robots, period, rng
        self.levels = [cfg.drawn(rng) if cfg.randomise_perturbations else cfg
                       for _ in range(n_robots)]      # each robot's episode: cfg, or drawn
        self.queues = [collections.deque() for _ in range(n_robots)]
        self.applied = np.zeros((n_robots, 2))        # what the wheels got last step
        self.truth = [None] * n_robots                # last true pose seen by odometry
        self.estimate = [None] * n_robots             # odometry's drifted pose
        self.history = [collections.deque() for _ in range(n_robots)]   # for odom_lag

    def reset(self, i: int, pose):
        """Robot i starts an episode at pose: nothing in flight, odometry exact again, and
        with randomise_perturbations the episode's levels drawn."""
        if self.cfg.randomise_perturbations:
            self.levels[i] = self.cfg.drawn(self.rng)
        self.queues[i].clear()
        self.applied[i] = 0.0
        self.truth[i] = self.estimate[i] = tuple(float(v) for v in pose)
        self.history[i].clear()

    # ---- actuation ----------------------------------------------------------------------
    def commands(self, commands) -> np.ndarray:
        commands = np.asarray(commands, float).reshape(self.n, 2)
        out = np.empty_like(commands)
        for i in range(self.n):
            c, q = self.levels[i], self.queues[i]
            q.append(commands[i].copy())
            # the command of command_latency steps ago; the robot stands until one arrives
            v, w = q.popleft() if len(q) > c.command_latency else (0.0, 0.0)
            if c.acceleration_limit > 0 and math.isfinite(v):
                dv = c.acceleration_limit * self.period
                v = min(max(v, self.applied[i, 0] - dv), self.applied[i, 0] + dv)
            if c.wheel_slip > 0:
                k = float(self.rng.uniform(1.0 - c.wheel_slip, 1.0))
                v, w = v * k, w * k
            out[i] = self.applied[i] = (v, w)
        return out

    def duration(self) -> float:
        j = self.cfg.period_jitter
        return self.period * (float(self.rng.uniform(1 - j, 1 + j)) if j > 0 else 1.0)

    # ---- the lidar ----------------------------------------------------------------------
    def scan(self, i: int, ranges, angle_min: float, angle_increment: float) -> np.ndarray:
        c = self.levels[i]
        r = np.array(ranges, np.float32)
        n = len(r)
        full = n * angle_increment >= 2 * math.pi - 1e-6
        if tuple(c.lidar_offset_error) != (0.0, 0.0):
            r = offset_scan(r, angle_min, angle_increment, c.lidar_offset_error, full)
        if c.lidar_yaw_error:
            # the reading stated at angle a was taken at a + yaw error
            k = np.arange(n) + int(round(c.lidar_yaw_error / angle_increment))
            if full:
                r = r[k % n]
            else:
                inside = (k >= 0) & (k < n)
                r = np.where(inside, r[np.clip(k, 0, n - 1)], np.float32(np.inf))
        if c.lidar_noise_fraction > 0:
            finite = np.isfinite(r) & (r > 0)
            r[finite] += (self.rng.standard_normal(int(finite.sum())) * c.lidar_noise_fraction
                          * r[finite]).astype(np.float32)
            r[finite] = np.maximum(r[finite], 0.0)
        if c.lidar_dropout > 0:
            lost = np.flatnonzero(self.rng.random(n) < c.lidar_dropout)
            r[lost] = np.array([np.nan, np.inf, 0.0], np.float32)[
                self.rng.integers(0, 3, len(lost))]
        return r

    # ---- odometry -----------------------------------------------------------------------
    def odometry(self, i: int, pose, twist) -> tuple[tuple, tuple]:
        c = self.levels[i]
        pose, twist = tuple(float(v) for v in pose), tuple(float(v) for v in twist)
        if self.truth[i] is None:
            self.reset(i, pose)
        if c.odom_drift_heading or c.odom_drift_scale:
            (x0, y0, t0), (ex, ey, et) = self.truth[i], self.estimate[i]
            dx, dy = pose[0] - x0, pose[1] - y0
            ds = math.hypot(dx, dy)
            if ds > 0 and math.cos(math.atan2(dy, dx) - t0) < 0:
                ds = -ds                                   # driving backwards
            dtheta = math.atan2(math.sin(pose[2] - t0), math.cos(pose[2] - t0))
            et_new = et + dtheta + c.odom_drift_heading * abs(ds)
            mid = et + 0.5 * (et_new - et)
            ds *= 1.0 + c.odom_drift_scale
            self.estimate[i] = (ex + ds * math.cos(mid), ey + ds * math.sin(mid), et_new)
        else:
            self.estimate[i] = pose
        self.truth[i] = pose
        out = (self.estimate[i], twist)
        if c.odom_lag:
            h = self.history[i]
            h.append(out)
            while len(h) > c.odom_lag + 1:
                h.popleft()
            out = h[0]
        return out


def offset_scan(r: np.ndarray, angle_min: float, angle_increment: float, offset,
                full: bool) -> np.ndarray:
    """The scan a lidar at `offset` (m, ahead and left of the stated origin) would read,
    re-projected from the points of the scan at the origin: each beam the nearest point in
    its direction, +inf where none falls (occlusion from the new viewpoint is
    approximate)."""
    n = len(r)
    angles = angle_min + np.arange(n) * angle_increment
    hit = np.isfinite(r) & (r > 0)
    px = r[hit] * np.cos(angles[hit]) - offset[0]
    py = r[hit] * np.sin(angles[hit]) - offset[1]
    k = np.round((np.arctan2(py, px) - angle_min) / angle_increment).astype(np.int64)
    if full:
        k %= n
    inside = (k >= 0) & (k < n)
    out = np.where(hit, np.float32(np.inf), r).astype(np.float32)
    np.minimum.at(out, k[inside], np.hypot(px, py)[inside].astype(np.float32))
    return out
