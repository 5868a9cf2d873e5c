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


def trail_features(past_xy, pose, radius: float) -> np.ndarray:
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
    if near.any():
        width = 2 * math.pi / TRAIL_SECTORS
        bearing = np.arctan2(dy[near], dx[near]) - pose[2]
        k = np.floor(((bearing + width / 2) % (2 * math.pi)) / width).astype(np.int64)
        np.add.at(out, k % TRAIL_SECTORS, 1.0 - d[near] / radius)
        out[:-1] = np.minimum(out[:-1] / NORM, 1.0)
    return out
