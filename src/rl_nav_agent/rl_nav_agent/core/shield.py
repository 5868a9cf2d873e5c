"""Safety shield: slow the commanded forward speed so the robot can stop short of the
obstacles the scan shows (a lidar collision monitor, as Nav2's collision_monitor is on a
real robot; the policy and its observation are unchanged, and stay mapless).

A command (v, w) is kept if the robot's protected disc (radius `shield_radius`, the
footprint plus a margin, centred on the scan's origin) can follow the arc of (v, w) for
its stopping distance, v * reaction_time + v^2 / (2 * deceleration), without coming
nearer than that radius to any scan point, or nearer than it already is to a point that
is already inside. Otherwise v is cut to the largest of a few fractions of itself that is
safe, keeping w (turning in place moves no part of a round robot toward anything); 0 if
none is. Reversing commands are left alone (the scan cannot promise what is behind a
robot that cannot see it reversing toward, and the default task does not reverse).

Only the scan is used, never a map: points are the valid finite ranges (REP-117), in the
scan frame, taken to be the robot's base frame.
"""

from __future__ import annotations

import math

import numpy as np

FRACTIONS = (1.0, 0.8, 0.6, 0.45, 0.3, 0.2, 0.1, 0.0)   # of v, tried in order
PATH_SAMPLES = 8                                      # points along each arc
REACH = 1.0                                           # m: points farther never matter


def scan_points(ranges, angle_min: float, angle_increment: float, range_min: float,
                range_max: float, reach: float = REACH) -> np.ndarray:
    """(n, 2) points (m, scan frame) of the scan's valid returns within reach (m); a -inf
    reading (REP-117: too close to measure) counts as a point at range_min."""
    r = np.asarray(ranges, dtype=np.float64)
    angles = angle_min + np.arange(r.size) * angle_increment
    r = np.where(np.isneginf(r), range_min, r)
    limit = min(range_max, reach) if range_max > 0 else reach
    keep = np.isfinite(r) & (r >= range_min) & (r <= limit)
    r, angles = r[keep], angles[keep]
    return np.stack([r * np.cos(angles), r * np.sin(angles)], axis=1)


def stopping_distance(v: float, deceleration: float, reaction_time: float) -> float:
    return v * reaction_time + v * v / (2.0 * deceleration)


def arc(v: float, w: float, length: float, samples: int = PATH_SAMPLES) -> np.ndarray:
    """(samples, 2) positions of the base along the arc of (v, w), up to `length` m."""
    s = np.linspace(length / samples, length, samples)
    if abs(w) < 1e-6 or v <= 0:
        return np.stack([s, np.zeros_like(s)], axis=1)
    radius = v / w                         # signed: w > 0 turns left
    phi = s / radius
    return np.stack([radius * np.sin(phi), radius * (1.0 - np.cos(phi))], axis=1)


def arc_is_safe(points: np.ndarray, v: float, w: float, radius: float,
                deceleration: float, reaction_time: float) -> bool:
    if v <= 0 or points.size == 0:
        return True
    path = arc(v, w, stopping_distance(v, deceleration, reaction_time))
    now = np.hypot(points[:, 0], points[:, 1])                    # (n,)
    along = np.hypot(path[:, None, 0] - points[None, :, 0],
                     path[:, None, 1] - points[None, :, 1])       # (samples, n)
    return bool(np.all(along >= np.minimum(now, radius)[None, :] - 1e-9))


def shield_command(v: float, w: float, points: np.ndarray, radius: float,
                   deceleration: float, reaction_time: float) -> tuple[float, float]:
    """(v, w) with v cut, if needed, to a speed the robot can stop from in time."""
    if radius <= 0 or v <= 0:
        return v, w
    for fraction in FRACTIONS:
        if arc_is_safe(points, v * fraction, w, radius, deceleration, reaction_time):
            return v * fraction, w
    return 0.0, w


def validate(radius: float, deceleration: float, reaction_time: float):
    if not (math.isfinite(radius) and radius >= 0):
        raise ValueError(f'shield_radius must be a finite number >= 0, got {radius}')
    if not (math.isfinite(deceleration) and deceleration > 0):
        raise ValueError(f'shield_deceleration must be > 0, got {deceleration}')
    if not (math.isfinite(reaction_time) and reaction_time >= 0):
        raise ValueError(f'shield_reaction_time must be >= 0, got {reaction_time}')
