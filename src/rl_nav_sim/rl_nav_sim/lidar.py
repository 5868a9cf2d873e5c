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


def _expand(counts: np.ndarray):
    """For pairs with `counts` beams each: (pair index, offset within pair) per beam."""
    total = int(counts.sum())
    pair = np.repeat(np.arange(len(counts)), counts)
    starts = np.cumsum(counts) - counts
    offset = np.arange(total) - np.repeat(starts, counts)
    return pair, offset


class Lidar:
    """Casts scans for R sensors at once. Geometry is given in the world frame.

    Segments must come from closed polygons wound counter-clockwise (World.segments()
    guarantees it): a sensor outside a polygon can then only see the edges that face it,
    and the others are skipped (back-face culling).
    """

    def __init__(self, config: LidarConfig, rng: np.random.Generator | None = None):
        self.config = config
        self.rng = rng if rng is not None else np.random.default_rng(0)
        angles = config.beam_angles()
        self._cos, self._sin = np.cos(angles), np.sin(angles)

    def _beam_ranges(self, rel_lo, rel_hi):
        """Beam index intervals [k0, k1] (possibly empty) covering relative angles.

        With a full circle one interval suffices (indices are taken modulo beams); a
        partial field of view needs the interval shifted by -2pi and +2pi as well, since a
        shape's interval may straddle +-pi.
        """
        c = self.config
        inc = c.angle_increment if c.beams > 1 else 1.0

        def interval(shift):
            k0 = np.ceil((rel_lo + shift - c.angle_min) / inc - 1e-9).astype(np.int64)
            k1 = np.floor((rel_hi + shift - c.angle_min) / inc + 1e-9).astype(np.int64)
            return k0, k1

        if c.full_circle:
            k0, k1 = interval(0.0)
            return [(k0, np.minimum(k1, k0 + c.beams - 1))]
        out = []
        for shift in (0.0, -TWO_PI, TWO_PI):
            k0, k1 = interval(shift)
            out.append((np.maximum(k0, 0), np.minimum(k1, c.beams - 1)))
        return out

    def _beams_of(self, lo, hi):
        """Expanded (pair, beam) arrays for angular intervals [lo, hi] per pair."""
        pairs, beams = [], []
        for k0, k1 in self._beam_ranges(lo, hi):
            counts = np.maximum(k1 - k0 + 1, 0)
            pair, off = _expand(counts)
            if len(pair):
                pairs.append(pair)
                beams.append((k0[pair] + off) % self.config.beams)
        if len(pairs) == 1:
            return pairs[0], beams[0]
        if not pairs:
            empty = np.zeros(0, dtype=np.int64)
            return empty, empty
        return np.concatenate(pairs), np.concatenate(beams)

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
        origins = np.asarray(origins, dtype=float).reshape(-1, 2)
        headings = np.asarray(headings, dtype=float).reshape(-1)
        n = len(origins)
        flat = np.full(n * c.beams, np.inf)
        cos_h, sin_h = np.cos(headings), np.sin(headings)
        hits = []
        if segments is not None and len(segments):
            hits.append(self._cast_segments(origins, cos_h, sin_h,
                                            np.asarray(segments, dtype=float),
                                            segment_owner, sensor_owner))
        if circles is not None and len(circles):
            hits.append(self._cast_circles(origins, cos_h, sin_h,
                                           np.asarray(circles, dtype=float),
                                           circle_owner, circle_exclude, sensor_owner))
        hits = [h for h in hits if h is not None]
        if hits:
            index = np.concatenate([h[0] for h in hits]) if len(hits) > 1 else hits[0][0]
            value = np.concatenate([h[1] for h in hits]) if len(hits) > 1 else hits[0][1]
            np.minimum.at(flat, index, value)
        ranges = flat.reshape(n, c.beams)
        if add_noise and c.noise_std > 0:
            hit = np.isfinite(ranges)
            ranges[hit] += self.rng.normal(0.0, c.noise_std, size=int(hit.sum()))
        ranges[ranges > c.range_max] = np.inf
        ranges[ranges < c.range_min] = -np.inf
        return ranges

    @staticmethod
    def _to_sensor_frame(px, py, origins, cos_h, sin_h):
        """World points (R, K) -> sensor-frame coordinates (R, K)."""
        dx = px - origins[:, 0:1]
        dy = py - origins[:, 1:2]
        return (dx * cos_h[:, None] + dy * sin_h[:, None],
                -dx * sin_h[:, None] + dy * cos_h[:, None])

    # ---- segments ---------------------------------------------------------------------
    def _cast_segments(self, origins, cos_h, sin_h, segs, owner, sensor_owner):
        c = self.config
        ax, ay = self._to_sensor_frame(segs[None, :, 0], segs[None, :, 1], origins, cos_h, sin_h)
        bx, by = self._to_sensor_frame(segs[None, :, 2], segs[None, :, 3], origins, cos_h, sin_h)
        ex, ey = bx - ax, by - ay
        # front faces of CCW polygons only: the sensor is on the edge's outer side
        ok = ax * ey - ay * ex < 0
        # out of range: the segment's nearest point is farther than range_max
        length2 = np.maximum(ex * ex + ey * ey, 1e-18)
        t = np.clip(-(ax * ex + ay * ey) / length2, 0.0, 1.0)
        ok &= np.hypot(ax + t * ex, ay + t * ey) <= c.range_max
        if owner is not None and sensor_owner is not None:
            ok &= np.asarray(sensor_owner)[:, None] == np.asarray(owner)[None, :]
        r_idx, s_idx = np.nonzero(ok)
        if not len(r_idx):
            return None
        pax, pay = ax[r_idx, s_idx], ay[r_idx, s_idx]
        pex, pey = ex[r_idx, s_idx], ey[r_idx, s_idx]
        # seen from outside a CCW polygon, a front face runs clockwise: from b to a
        hi = np.arctan2(pay, pax)
        lo = np.arctan2(pay + pey, pax + pex)
        lo = np.where(lo > hi, lo - TWO_PI, lo)
        pair, beam = self._beams_of(lo, hi)
        if not len(pair):
            return None
        dx, dy = self._cos[beam], self._sin[beam]
        qax, qay, qex, qey = pax[pair], pay[pair], pex[pair], pey[pair]
        denom = dx * qey - dy * qex
        denom = np.where(np.abs(denom) < 1e-12, np.nan, denom)
        tt = (qax * qey - qay * qex) / denom
        u = (qax * dy - qay * dx) / denom
        valid = (tt >= 0) & (u >= -1e-9) & (u <= 1 + 1e-9)
        index = r_idx[pair] * c.beams + beam
        return index[valid], tt[valid]

    # ---- circles ----------------------------------------------------------------------
    def _cast_circles(self, origins, cos_h, sin_h, circles, owner, exclude, sensor_owner):
        c = self.config
        px, py = self._to_sensor_frame(circles[None, :, 0], circles[None, :, 1], origins,
                                       cos_h, sin_h)
        d = np.hypot(px, py)
        rad = np.broadcast_to(circles[None, :, 2], d.shape)
        ok = (d - rad <= c.range_max) & (d > rad)              # inside a circle: no return
        if owner is not None and sensor_owner is not None:
            ok &= np.asarray(sensor_owner)[:, None] == np.asarray(owner)[None, :]
        if exclude is not None:
            ok &= np.asarray(exclude)[None, :] != np.arange(len(origins))[:, None]
        r_idx, c_idx = np.nonzero(ok)
        if not len(r_idx):
            return None
        cx, cy = px[r_idx, c_idx], py[r_idx, c_idx]
        dd, rr = d[r_idx, c_idx], rad[r_idx, c_idx]
        centre = np.arctan2(cy, cx)
        half = np.arcsin(np.clip(rr / dd, 0.0, 1.0))
        pair, beam = self._beams_of(centre - half, centre + half)
        if not len(pair):
            return None
        dx, dy = self._cos[beam], self._sin[beam]
        qx, qy, qr = cx[pair], cy[pair], rr[pair]
        proj = qx * dx + qy * dy
        disc = qr * qr - ((qx * qx + qy * qy) - proj * proj)
        valid = (disc >= 0) & (proj > 0)
        tt = proj - np.sqrt(np.maximum(disc, 0.0))
        index = r_idx[pair] * c.beams + beam
        return index[valid], tt[valid]
