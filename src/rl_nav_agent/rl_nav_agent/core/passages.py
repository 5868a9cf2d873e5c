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


def free_travel(points: np.ndarray, angles: np.ndarray, radius: float,
                limit: float) -> np.ndarray:
    """For each heading in angles (any shape), the distance, m, in [0, limit], that a disc
    of radius centred at the origin can move along it before it touches one of points
    ((n, 2), m)."""
    flat = angles.reshape(-1)
    out = np.full(flat.shape, float(limit))
    if points.size:
        c, s = np.cos(flat)[:, None], np.sin(flat)[:, None]
        along = points[None, :, 0] * c + points[None, :, 1] * s       # (h, n)
        across = points[None, :, 1] * c - points[None, :, 0] * s
        reach = radius * radius - across * across
        blocks = (reach > 0) & (along > 0)
        at = np.where(blocks, along - np.sqrt(np.maximum(reach, 0.0)), np.inf)
        out = np.clip(np.min(at, axis=1), 0.0, limit)
    return out.reshape(angles.shape)


def passage_sectors(ranges, angle_min: float, angle_increment: float, range_min: float,
                    range_max: float, sectors: int, fov: float, max_range: float,
                    radius: float) -> np.ndarray:
    """(sectors,) the farthest straight run of the disc over each sector's headings,
    / max_range, in [0, 1]."""
    points = scan_points(ranges, angle_min, angle_increment, range_min, range_max,
                         reach=max_range + radius)
    angles = headings(sectors, fov)
    return free_travel(points, angles, radius, max_range).max(axis=1) / max_range
