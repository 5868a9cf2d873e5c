"""A second, independent 2D lidar model: every beam against every shape, in closed form.

Used by the kinematic simulator. Where lidar.py culls shapes by the arc they subtend and
intersects only the beams inside it, this model solves each (beam, segment) and
(beam, circle) pair with broadcasting and keeps the nearest hit: simpler, O(beams x
shapes), and free of any shared code with lidar.py, so the two can check each other.

Geometry: the scan covers `fov` centred on the laser's +x axis (REP-103, angles
counter-clockwise); the first beam is at -fov/2 and the last at +fov/2 (a full circle
starts at -pi and leaves out +pi). Ranges follow REP-117: +inf when nothing is within
range_max, -inf when the return is closer than range_min.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class RayLidarConfig:
    beams: int = 216
    fov: float = 1.5 * math.pi    # rad (270 degrees)
    range_min: float = 0.05       # m
    range_max: float = 6.0        # m
    noise_std: float = 0.01       # m, Gaussian, added to returns within range
    x_offset: float = 0.0         # m, laser ahead of base_link along +x

    def __post_init__(self):
        if self.beams < 2:
            raise ValueError(f'lidar beams must be >= 2, got {self.beams}')
        if not 0.0 < self.fov <= TWO_PI + 1e-9:
            raise ValueError(f'lidar fov must be in (0, 2*pi], got {self.fov}')
        if not 0.0 <= self.range_min < self.range_max < math.inf:
            raise ValueError(f'need 0 <= range_min < range_max < inf, got {self.range_min}, '
                             f'{self.range_max}')
        if not (self.noise_std >= 0 and math.isfinite(self.noise_std)):
            raise ValueError(f'lidar noise_std must be a finite number >= 0, got '
                             f'{self.noise_std}')
        if not math.isfinite(self.x_offset):
            raise ValueError(f'lidar x_offset must be finite, got {self.x_offset}')

    @property
    def full_circle(self) -> bool:
        return self.fov >= TWO_PI - 1e-9

    @property
    def angle_min(self) -> float:
        return -math.pi if self.full_circle else -self.fov / 2.0

    @property
    def angle_increment(self) -> float:
        return TWO_PI / self.beams if self.full_circle else self.fov / (self.beams - 1)

    @property
    def angle_max(self) -> float:
        return self.angle_min + (self.beams - 1) * self.angle_increment

    def beam_angles(self) -> np.ndarray:
        return self.angle_min + np.arange(self.beams) * self.angle_increment


def _cross(ax, ay, bx, by):
    return ax * by - ay * bx


class RayLidar:
    def __init__(self, config: RayLidarConfig, rng: np.random.Generator | None = None):
        self.cfg = config
        self.rng = rng if rng is not None else np.random.default_rng(0)
        angles = config.beam_angles()
        self._cos, self._sin = np.cos(angles), np.sin(angles)

    def origin(self, pose) -> tuple[float, float]:
        """The laser's position for a base_link pose (x, y, theta)."""
        x, y, theta = pose
        return (x + self.cfg.x_offset * math.cos(theta),
                y + self.cfg.x_offset * math.sin(theta))

    def distances(self, pose, segments: np.ndarray, circles: np.ndarray) -> np.ndarray:
        """(beams,) exact distance to the first surface along each beam, inf if none.

        segments (S, 4) x0, y0, x1, y1; circles (C, 3) cx, cy, r; world frame.
        """
        ox, oy = self.origin(pose)
        c, s = math.cos(pose[2]), math.sin(pose[2])
        dx = (c * self._cos - s * self._sin)[:, None]     # beam directions, world frame
        dy = (s * self._cos + c * self._sin)[:, None]
        best = np.full(self.cfg.beams, np.inf)
        if len(segments):
            ax, ay = segments[None, :, 0] - ox, segments[None, :, 1] - oy
            ex = segments[None, :, 2] - segments[None, :, 0]
            ey = segments[None, :, 3] - segments[None, :, 1]
            denom = _cross(dx, dy, ex, ey)
            with np.errstate(divide='ignore', invalid='ignore'):
                t = _cross(ax, ay, ex, ey) / denom
                u = _cross(ax, ay, dx, dy) / denom
            hit = (np.abs(denom) > 1e-12) & (t >= 0.0) & (u >= 0.0) & (u <= 1.0)
            best = np.minimum(best, np.where(hit, t, np.inf).min(axis=1))
        if len(circles):
            cx, cy = circles[None, :, 0] - ox, circles[None, :, 1] - oy
            r = circles[None, :, 2]
            along = cx * dx + cy * dy                     # projection of the centre
            miss2 = cx * cx + cy * cy - along * along     # squared distance ray-centre
            half = np.sqrt(np.maximum(r * r - miss2, 0.0))
            inside = cx * cx + cy * cy <= r * r
            near = along - half
            t = np.where(inside, 0.0, near)
            hit = inside | ((miss2 <= r * r) & (near >= 0.0))
            best = np.minimum(best, np.where(hit, t, np.inf).min(axis=1))
        return best

    def scan(self, pose, segments: np.ndarray, circles: np.ndarray) -> np.ndarray:
        """(beams,) float32 REP-117 ranges: noisy returns within [range_min, range_max]."""
        cfg = self.cfg
        d = self.distances(pose, segments, circles)
        finite = np.isfinite(d)
        if cfg.noise_std > 0:
            d[finite] += self.rng.normal(0.0, cfg.noise_std, int(finite.sum()))
        out = np.where(finite & (d > cfg.range_max), np.inf, d)
        out = np.where(finite & (d < cfg.range_min), -np.inf, out)
        return out.astype(np.float32)
