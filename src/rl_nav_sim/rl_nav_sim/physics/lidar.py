"""Vectorised 2D lidar: ranges of many beams against segments and circles, for many robots.

Instead of testing every beam against every shape, each (robot, shape) pair first computes
the angular interval the shape subtends from the sensor; only the beams inside it are
intersected. All pairs are expanded together with numpy (no Python loop over beams, shapes
or robots), so a 360-beam scan costs about as much as the beams that actually hit
something. Ranges follow REP-117: +inf when nothing is within range_max, -inf when the
return is closer than range_min.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class LidarConfig:
    beams: int = 360
    fov: float = TWO_PI          # rad; TWO_PI = full circle
    range_min: float = 0.12      # m
    range_max: float = 3.5       # m
    noise_std: float = 0.0       # m, Gaussian, added to valid returns

    def __post_init__(self):
        if self.beams < 1:
            raise ValueError(f'lidar beams must be >= 1, got {self.beams}')
        if not 0.0 < self.fov <= TWO_PI + 1e-9:
            raise ValueError(f'lidar fov must be in (0, 2*pi], got {self.fov}')
        if not 0.0 <= self.range_min < self.range_max:
            raise ValueError(f'need 0 <= range_min < range_max, got {self.range_min}, '
                             f'{self.range_max}')
        if self.noise_std < 0:
            raise ValueError(f'lidar noise_std must be >= 0, got {self.noise_std}')

    @property
    def full_circle(self) -> bool:
        return self.fov >= TWO_PI - 1e-9

    @property
    def angle_increment(self) -> float:
        if self.full_circle:
            return TWO_PI / self.beams
        return self.fov / (self.beams - 1) if self.beams > 1 else 0.0

    @property
    def angle_min(self) -> float:
        return -math.pi if self.full_circle else -self.fov / 2.0

    @property
    def angle_max(self) -> float:
        return self.angle_min + (self.beams - 1) * self.angle_increment

    def beam_angles(self) -> np.ndarray:
        return self.angle_min + np.arange(self.beams) * self.angle_increment


def _expand(counts: np.ndarray, k0: np.ndarray):
    """For pairs covering counts[p] beams from k0[p]: (pair index, beam index) per beam."""
    total = int(counts.sum())
    pair = np.repeat(np.arange(len(counts)), counts)
    beam = np.repeat(k0 - (np.cumsum(counts) - counts), counts) + np.arange(total)
    return pair, beam


class Lidar:
    """Casts scans for R sensors at once. Geometry is given in the world frame.

    Segments must come from closed polygons wound counter-clockwise (World.segments()
    guarantees it): a sensor outside a polygon sees only the edges that face it, and the
    others are skipped (back-face culling). A front face, seen from the sensor, runs
    clockwise from its first to its second endpoint, which fixes its angular interval.
    """

    def __init__(self, config: LidarConfig, rng: np.random.Generator | None = None):
        self.config = config
        self.rng = rng if rng is not None else np.random.default_rng(0)
        self._angles = config.beam_angles()
        self._inv_inc = 1.0 / config.angle_increment if config.beams > 1 else 1.0
        self._seg_src = None

    def _segment_parts(self, segments):
        """Endpoints, edge vectors, midpoints and half-lengths, cached per array."""
        if segments is not self._seg_src:
            segs = np.asarray(segments, dtype=float)
            ex, ey = segs[:, 2] - segs[:, 0], segs[:, 3] - segs[:, 1]
            self._seg_parts = (segs[:, 0], segs[:, 1], ex, ey,
                               segs[:, 0] + ex / 2, segs[:, 1] + ey / 2, np.hypot(ex, ey) / 2)
            self._seg_src = segments
        return self._seg_parts

    def cast(self, origins, headings, segments=None, segment_owner=None, circles=None,
             circle_owner=None, circle_exclude=None, sensor_owner=None, add_noise=True):
        """Ranges (R, beams) in m.

        origins (R, 2) and headings (R,) are the sensor poses. segments (S, 4) are
        x0, y0, x1, y1; circles (C, 3) are cx, cy, r. With several arenas, *_owner give
        the arena of each segment / circle and sensor_owner that of each sensor (pairs of
        different arenas are skipped); circle_exclude (C,) names the sensor a circle belongs
        to (a robot's own body), or -1.
        """
        c = self.config
        beams = c.beams
        origins = np.asarray(origins, dtype=float).reshape(-1, 2)
        headings = np.asarray(headings, dtype=float).reshape(-1)
        n = len(origins)
        ox, oy = origins[:, 0:1], origins[:, 1:2]
        flat = np.full(n * beams, np.inf)
        lo_parts, span_parts, robot_parts = [], [], []

        # -- segment pairs: (robot, front-facing segment within range) --
        n_seg = 0
        if segments is not None and len(segments):
            ax, ay, ex, ey, mx, my, half = self._segment_parts(segments)
            rx, ry = ax - ox, ay - oy                          # (R, S)
            ok = rx * ey < ry * ex                             # cross(a - o, e) < 0
            ok &= np.hypot(mx - ox, my - oy) - half <= c.range_max
            if segment_owner is not None and sensor_owner is not None:
                ok &= np.asarray(sensor_owner)[:, None] == np.asarray(segment_owner)[None, :]
            r_s, s_s = np.nonzero(ok)
            n_seg = len(r_s)
            if n_seg:
                pax, pay = rx[r_s, s_s], ry[r_s, s_s]
                pex, pey = ex[s_s], ey[s_s]
                seg_cross = pax * pey - pay * pex              # < 0 for front faces
                head = headings[r_s]
                hi = np.arctan2(pay, pax) - head
                lo = np.arctan2(pay + pey, pax + pex) - head
                lo_parts.append(lo)
                span_parts.append((hi - lo) % TWO_PI)
                robot_parts.append(r_s)

        # -- circle pairs: (robot, circle within range, sensor outside it) --
        n_circ = 0
        if circles is not None and len(circles):
            circles = np.asarray(circles, dtype=float)
            cr = circles[:, 2]
            px, py = circles[:, 0] - ox, circles[:, 1] - oy    # (R, C)
            d2 = px * px + py * py
            ok = (d2 > cr * cr) & (d2 <= (c.range_max + cr) ** 2)
            if circle_owner is not None and sensor_owner is not None:
                ok &= np.asarray(sensor_owner)[:, None] == np.asarray(circle_owner)[None, :]
            if circle_exclude is not None:
                ok &= np.asarray(circle_exclude)[None, :] != np.arange(n)[:, None]
            r_c, c_c = np.nonzero(ok)
            n_circ = len(r_c)
            if n_circ:
                qx, qy, qd2 = px[r_c, c_c], py[r_c, c_c], d2[r_c, c_c]
                qr2 = cr[c_c] ** 2
                half_angle = np.arcsin(np.sqrt(qr2 / qd2))
                lo = np.arctan2(qy, qx) - headings[r_c] - half_angle
                lo_parts.append(lo)
                span_parts.append(2.0 * half_angle)
                robot_parts.append(r_c)

        if lo_parts:
            lo = np.concatenate(lo_parts) if len(lo_parts) > 1 else lo_parts[0]
            span = np.concatenate(span_parts) if len(span_parts) > 1 else span_parts[0]
            robot = np.concatenate(robot_parts) if len(robot_parts) > 1 else robot_parts[0]
            lo = (lo + math.pi) % TWO_PI - math.pi
            dirs = self._angles[None, :] + headings[:, None]
            cos_t, sin_t = np.cos(dirs).ravel(), np.sin(dirs).ravel()
            index_parts, t_parts = [], []
            for shift in ((0.0,) if c.full_circle else (0.0, -TWO_PI)):
                k0, counts = self._beam_interval(lo + shift, span)
                if not counts.any():
                    continue
                pair, beam = _expand(counts, k0)
                if c.full_circle:
                    beam %= beams
                index = robot[pair] * beams + beam
                dx, dy = cos_t[index], sin_t[index]
                split = int(counts[:n_seg].sum())
                if split:   # ray-segment: t = cross(a, e) / cross(d, e)
                    ps = pair[:split]
                    t_parts.append(seg_cross[ps] / (dx[:split] * pey[ps] - dy[:split] * pex[ps]))
                if split < len(pair):   # ray-circle: nearest root of |t d - p| = r
                    pc = pair[split:] - n_seg
                    cx_, cy_ = qx[pc], qy[pc]
                    proj = cx_ * dx[split:] + cy_ * dy[split:]
                    disc = np.maximum(qr2[pc] - qd2[pc] + proj * proj, 0.0)
                    t_parts.append(proj - np.sqrt(disc))
                index_parts.append(index)
            if index_parts:
                np.minimum.at(flat, np.concatenate(index_parts), np.concatenate(t_parts))
        ranges = flat.reshape(n, beams)
        if add_noise and c.noise_std > 0:
            hit = np.isfinite(ranges)
            ranges[hit] += self.rng.normal(0.0, c.noise_std, size=int(hit.sum()))
        ranges[ranges > c.range_max] = np.inf
        ranges[ranges < c.range_min] = -np.inf
        return ranges

    def _beam_interval(self, lo, span):
        """First beam index and beam count inside [lo, lo + span] (relative angles)."""
        c = self.config
        x = (lo - c.angle_min) * self._inv_inc
        k0 = np.ceil(x - 1e-9)
        counts = np.floor(x + span * self._inv_inc + 1e-9) - k0 + 1.0
        if not c.full_circle:   # only beams 0 .. beams-1 exist
            low = np.maximum(k0, 0.0)
            counts -= low - k0
            k0 = low
            np.minimum(counts, c.beams - k0, out=counts)
        np.minimum(counts, c.beams, out=counts)
        np.maximum(counts, 0.0, out=counts)
        return k0.astype(np.int64), counts.astype(np.int64)
