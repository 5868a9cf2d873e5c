"""Passages: how far the robot's disc could drive straight, in each lidar sector.

A sector's min-pooled distance (observation.scan_sectors) is the nearest return anywhere in
its arc, so a gap the robot fits through can read as closed: at 13.5 degrees a sector, a
0.55 m gap 2 m ahead spans barely more than one sector, and the points on either side of it
close both. This feature asks the question the gap poses instead. For headings every
`PASSAGE_STEP` rad or less across each sector, it finds how far a disc of `radius` (the
footprint plus a margin) centred on the scan origin could travel along the heading before
touching a scan point, and reports the farthest over the sector's headings, / max_range
(1 = a clear run of max_range or more).

Only the scan is used (no map): the points are the scan's valid finite returns (REP-117,
as core/shield.py reads them). A point behind the disc's centre along a heading never
blocks it (the disc moves away from it), so a robot already grazing a wall can still read
the way out.
"""

from __future__ import annotations

import functools
import math

import numpy as np


PASSAGE_STEP = math.radians(1.0)   # rad: headings this close or closer within a sector


def headings(sectors: int, fov: float) -> np.ndarray:
    """(sectors, k) candidate headings, rad, evenly inside each of the sectors that split
    fov (centred ahead) into equal arcs."""
    width = fov / sectors
    k = max(1, math.ceil(width / PASSAGE_STEP - 1e-9))
    offsets = (np.arange(k) + 0.5) / k
    return -fov / 2 + (np.arange(sectors)[:, None] + offsets[None, :]) * width


def grid_travel(points: np.ndarray, first: float, step: float, count: int, radius: float,
                limit: float) -> np.ndarray:
    """For each heading first + k step (k < count), the distance, m, in [0, limit], that
    a disc of radius centred at the origin can move along it before it touches one of
    points ((n, 2), m): the least, over the points ahead of the centre (along > 0) and
    nearer the heading's line than radius (|across| < radius), of along - sqrt(radius^2 -
    across^2). Computed point by point: a point at range r blocks only the headings
    within asin(radius / r) of its bearing (all those ahead of it when r <= radius), so
    only those pairs are formed (a tenth of the work of all pairs for a 360-beam scan)."""
    out = np.full(count, float(limit))
    if points.size == 0:
        return out
    r = np.hypot(points[:, 0], points[:, 1])
    bearing = np.arctan2(points[:, 1], points[:, 0])
    half = np.where(r > radius, np.arcsin(np.minimum(radius / np.maximum(r, 1e-12), 1.0)),
                    math.pi / 2)
    # each point's window of headings, (bearing - half, bearing + half), also a turn
    # either way round (a window across +-pi), as grid indices
    r, half = np.tile(r, 3), np.tile(half, 3)
    bearing = np.concatenate([bearing, bearing - 2 * math.pi, bearing + 2 * math.pi])
    lo = np.floor((bearing - half - first) / step).astype(np.int64) + 1
    hi = np.ceil((bearing + half - first) / step).astype(np.int64) - 1
    lo, hi = np.maximum(lo, 0), np.minimum(hi, count - 1)
    n = np.maximum(hi - lo + 1, 0)
    if not n.sum():
        return out
    owner = np.repeat(np.arange(n.size), n)
    k = lo[owner] + np.arange(owner.size) - np.repeat(np.cumsum(n) - n, n)
    delta = first + k * step - bearing[owner]
    rr = r[owner]
    across = rr * np.sin(delta)
    along = rr * np.cos(delta)
    reach = radius * radius - across * across
    keep = (reach > 0) & (along > 0)
    at = np.clip(along[keep] - np.sqrt(reach[keep]), 0.0, limit)
    np.minimum.at(out, k[keep], at)
    return out


# Points at least radius / sin(BAND) away block only headings within BAND of their bearing;
# passage_sectors handles them with a fixed, cached gather of the beams around each heading
# (no per-scan index work), and the few nearer points against every heading. On real scans
# this is 1.6x as fast as grid_travel (benchmarks/bench_observation.py), and the same.
BAND = math.radians(30.0)


@functools.lru_cache(maxsize=32)
def band_plan(beams: int, angle_min: float, angle_increment: float, first: float,
              step: float, count: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """For each heading first + k step, the beams (of a scan of `beams` at angle_min + j
    angle_increment) whose bearing lies within BAND of it, either way round, padded to a
    common width with beam index `beams` (a reading past every limit): (index (count, w),
    sin^2 and cos of heading - bearing (count, w))."""
    k = first + np.arange(count) * step
    bearing = angle_min + np.arange(beams) * angle_increment
    delta = np.angle(np.exp(1j * (k[:, None] - bearing[None, :])))     # wrapped to +-pi
    near = np.abs(delta) < BAND
    width = max(int(near.sum(axis=1).max(initial=0)), 1)
    index = np.full((count, width), beams, np.int64)
    offset = np.zeros((count, width))
    for row in range(count):
        cols = np.flatnonzero(near[row])
        index[row, :cols.size] = cols
        offset[row, :cols.size] = delta[row, cols]
    return index, np.sin(offset) ** 2, np.cos(offset)


def passage_travel(ranges, angle_min: float, angle_increment: float, range_min: float,
                   range_max: float, first: float, step: float, count: int, radius: float,
                   limit: float) -> np.ndarray:
    """grid_travel of the scan's points (shield.scan_points within limit + radius), from
    the ranges directly: the far points through band_plan, the near ones (closer than
    radius / sin(BAND)) against every heading."""
    r = np.asarray(ranges, dtype=np.float64).reshape(-1)
    r = np.where(np.isneginf(r), range_min, r)
    reach = limit + radius
    top = min(range_max, reach) if range_max > 0 else reach
    valid = np.isfinite(r) & (r >= range_min) & (r <= top)
    near = valid & (r < radius / math.sin(BAND))
    index, sin2, cos = band_plan(r.size, float(angle_min), float(angle_increment),
                                 float(first), float(step), int(count))
    far = np.append(np.where(valid & ~near, r, 1e6), 1e6)[index]    # 1e6: ends past limit
    room = radius * radius - far * far * sin2
    open_ = room > 0
    at = np.where(open_, far * cos - np.sqrt(np.where(open_, room, 0.0)), limit)
    out = np.clip(at.min(axis=1), 0.0, limit)
    if near.any():                   # few: every heading against every near point
        delta = (first + np.arange(count) * step)[:, None] - (
            angle_min + np.flatnonzero(near) * angle_increment)[None, :]
        rn = r[near][None, :]
        room = radius * radius - (rn * np.sin(delta)) ** 2
        along = rn * np.cos(delta)
        open_ = (room > 0) & (along > 0)
        at = np.where(open_, along - np.sqrt(np.where(open_, room, 0.0)), limit)
        out = np.minimum(out, np.clip(at.min(axis=1), 0.0, limit))
    return out


def passage_sectors(ranges, angle_min: float, angle_increment: float, range_min: float,
                    range_max: float, sectors: int, fov: float, max_range: float,
                    radius: float) -> np.ndarray:
    """(sectors,) the farthest straight run of the disc over each sector's headings,
    / max_range, in [0, 1]."""
    angles = headings(sectors, fov)
    travel = passage_travel(ranges, angle_min, angle_increment, range_min, range_max,
                            float(angles[0, 0]), fov / angles.size, angles.size, radius,
                            max_range)
    return travel.reshape(angles.shape).max(axis=1) / max_range
