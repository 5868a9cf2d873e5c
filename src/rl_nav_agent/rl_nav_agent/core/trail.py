"""Where the robot has been, as the policy's memory: from its own odometry, still mapless.

A reactive policy caught in a dead end (a maze's pocket, a room whose door lies behind it)
cannot tell having just arrived from having circled there for a minute. These inputs tell
it: for each of TRAIL_SECTORS bearings (the full circle, robot frame, sector 0 centred
ahead, counter-clockwise), how much of its past path lies that way within `radius`, each
past position weighted 1 - distance / radius (the last SKIP_STEPS left out: they are always
right behind it, and positions nearer than NEAR are the robot's own place, not a
direction), / NORM and clipped to 1; then the share of the last STAY_STEPS positions within
STAY_RADIUS of here (1: it has not left this spot for STAY_STEPS steps).

    features = trail_features(past_xy, pose, radius)      # (TRAIL_SECTORS + 1,) in [0, 1]
"""

from __future__ import annotations

import math

import numpy as np

TRAIL_SECTORS = 8
SKIP_STEPS = 10           # 1 s at the 0.1 s step
NEAR = 0.15               # m
NORM = 15.0               # weighted positions that read as 1 (1.5 s spent right there)
STAY_STEPS = 50           # 5 s
STAY_RADIUS = 0.5         # m
DIM = TRAIL_SECTORS + 1


import os
VISIBLE = float(os.environ.get('RL_NAV_TRAIL_VISIBLE', '0'))   # prototype: margin, m; 0 = off


def visible(scan, bearing, d, margin):
    """Which past positions (bearing in the robot frame, distance d) the scan sees: nearer
    than the beam nearest their bearing reads, + margin (outside its arc: kept)."""
    r = np.asarray(scan['ranges'], np.float64)
    r = np.where(np.isfinite(r), r, np.inf)
    inc = scan['angle_increment']
    n = len(r)
    b = (bearing - scan['angle_min']) % (2 * math.pi)
    k = np.rint(b / inc).astype(np.int64)
    full = n * inc >= 2 * math.pi - 1e-6
    k = k % n if full else k
    inside = (k >= 0) & (k < n)
    out = np.ones(len(d), bool)
    out[inside] = d[inside] < r[k[inside]] + margin
    return out


def trail_features(past_xy, pose, radius: float, scan=None) -> np.ndarray:
    """(DIM,) the trail inputs of the positions past_xy ((n, 2), oldest first, odometry
    frame) seen from pose (x, y, yaw)."""
    out = np.zeros(DIM)
    pts = np.asarray(past_xy, np.float64).reshape(-1, 2)
    if not len(pts):
        return out
    dx, dy = pts[:, 0] - pose[0], pts[:, 1] - pose[1]
    d = np.hypot(dx, dy)
    out[-1] = np.count_nonzero(d[-STAY_STEPS:] < STAY_RADIUS) / STAY_STEPS
    old = slice(0, max(len(pts) - SKIP_STEPS, 0))
    dx, dy, d = dx[old], dy[old], d[old]
    near = (d < radius) & (d > NEAR)
    if VISIBLE > 0 and scan is not None and near.any():
        idx = np.flatnonzero(near)
        seen = visible(scan, np.arctan2(dy[idx], dx[idx]) - pose[2], d[idx], VISIBLE)
        near[idx[~seen]] = False
    if near.any():
        width = 2 * math.pi / TRAIL_SECTORS
        bearing = np.arctan2(dy[near], dx[near]) - pose[2]
        k = np.floor(((bearing + width / 2) % (2 * math.pi)) / width).astype(np.int64)
        np.add.at(out, k % TRAIL_SECTORS, 1.0 - d[near] / radius)
        out[:-1] = np.minimum(out[:-1] / NORM, 1.0)
    return out
