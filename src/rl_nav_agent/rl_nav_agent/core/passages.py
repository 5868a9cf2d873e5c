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

import math

import numpy as np

from rl_nav_agent.core.shield import scan_points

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


def passage_sectors(ranges, angle_min: float, angle_increment: float, range_min: float,
                    range_max: float, sectors: int, fov: float, max_range: float,
                    radius: float) -> np.ndarray:
    """(sectors,) the farthest straight run of the disc over each sector's headings,
    / max_range, in [0, 1]."""
    points = scan_points(ranges, angle_min, angle_increment, range_min, range_max,
                         reach=max_range + radius)
    angles = headings(sectors, fov)
    step = fov / angles.size
    travel = grid_travel(points, float(angles[0, 0]), step, angles.size, radius, max_range)
    return travel.reshape(angles.shape).max(axis=1) / max_range
