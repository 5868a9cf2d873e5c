"""Clearance queries and start/goal sampling in free space.

`clearance(world, points)` is the distance from each point to the nearest static obstacle
surface (0 inside an obstacle). Start and goal are drawn uniformly in the room, rejected
until both have the requested clearance and are far enough apart.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

# Seeds reserved for evaluation (rl_nav_common.episodes): never drawn for training episodes.
from rl_nav_common.episodes import EVAL_SEED_BASE, EVAL_SEEDS  # noqa: F401 (re-exported)
from rl_nav_sim.environment.world import World


def training_seed(rng: np.random.Generator) -> int:
    """A seed for a training episode, outside the held-out evaluation range."""
    return int(rng.integers(0, EVAL_SEED_BASE))


def nearest_segment_distance(points: np.ndarray, segments: np.ndarray,
                             chunk: int = 1024) -> np.ndarray:
    """(P,) distance from each of points (P, 2) to the nearest of segments (S, 4): x0, y0,
    x1, y1. A room's planning grid is 10^4 points against 10^2 segments, for every
    demonstration episode and solvability check, so the (P, S) work goes in chunks of
    points small enough to stay in cache, per coordinate (no reductions over a trailing
    axis of two), in place, squared until the one square root of the minimum (5 times the
    speed of the plain (P, S) form on an office's grid, with the same results)."""
    points = np.asarray(points, dtype=float)
    ax, ay = segments[:, 0], segments[:, 1]
    dx, dy = segments[:, 2] - ax, segments[:, 3] - ay
    length2 = np.maximum(dx * dx + dy * dy, 1e-18)
    out = np.empty(len(points))
    for start in range(0, len(points), chunk):
        part = points[start:start + chunk]
        rx, ry = part[:, 0:1] - ax, part[:, 1:2] - ay
        t = np.clip((rx * dx + ry * dy) / length2, 0.0, 1.0)
        rx -= t * dx
        ry -= t * dy
        rx *= rx
        ry *= ry
        rx += ry
        out[start:start + chunk] = rx.min(axis=1)
    return np.sqrt(out)


def nearest_circle_distance(points: np.ndarray, circles: np.ndarray,
                            chunk: int = 1024) -> np.ndarray:
    """(P,) distance from each of points (P, 2) to the nearest surface of circles (C, 3):
    cx, cy, r; 0 inside one. In chunks of points, per coordinate, in place, as
    nearest_segment_distance (a forest's grid is 10^4 cells against 10^2 poles)."""
    points = np.asarray(points, dtype=float)
    cx, cy, r = circles[:, 0], circles[:, 1], circles[:, 2]
    out = np.empty(len(points))
    for start in range(0, len(points), chunk):
        part = points[start:start + chunk]
        dx, dy = part[:, 0:1] - cx, part[:, 1:2] - cy
        dx *= dx
        dy *= dy
        dx += dy
        np.sqrt(dx, out=dx)
        dx -= r
        out[start:start + chunk] = dx.min(axis=1)
    return np.maximum(out, 0.0)


def inside_convex(points: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """(P,) True where points lie inside the convex polygon (either winding)."""
    edges = np.roll(poly, -1, axis=0) - poly
    rel = points[:, None, :] - poly[None, :, :]
    cross = edges[None, :, 0] * rel[..., 1] - edges[None, :, 1] * rel[..., 0]
    return np.all(cross > 0, axis=1) | np.all(cross < 0, axis=1)


def clearance(world: World, points: np.ndarray, include_moving: bool = False) -> np.ndarray:
    """Distance from each point to the nearest obstacle surface; 0 inside obstacles."""
    points = np.atleast_2d(np.asarray(points, dtype=float))
    best = np.full(len(points), np.inf)
    segs = world.segments()
    if len(segs):
        best = np.minimum(best, nearest_segment_distance(points, segs))
    for poly in world.polygons():             # only the points in its bounding box
        lo, hi = poly.min(axis=0), poly.max(axis=0)
        near = np.flatnonzero(np.all((points >= lo) & (points <= hi), axis=1))
        if len(near):
            best[near[inside_convex(points[near], poly)]] = 0.0
    circles = world.circles()
    if include_moving and world.moving:
        extra = [(m.waypoints[0][0], m.waypoints[0][1], m.radius) for m in world.moving]
        circles = np.vstack([circles, np.asarray(extra)])
    if len(circles):
        best = np.minimum(best, nearest_circle_distance(points, circles))
    # outside the room counts as inside an obstacle
    sx, sy = world.size
    outside = ((points[:, 0] < 0) | (points[:, 0] > sx) | (points[:, 1] < 0)
               | (points[:, 1] > sy))
    best[outside] = 0.0
    return best


@dataclass(frozen=True)
class StartGoal:
    start: tuple[float, float, float]     # x, y, theta (m, m, rad), world frame
    goal: tuple[float, float]             # x, y (m)


class SamplingError(RuntimeError):
    """No start/goal pair satisfying the constraints was found."""


def sample_start_goal(world: World, rng: np.random.Generator, min_clearance: float,
                      min_distance: float, max_distance: float = math.inf,
                      batch: int = 256, attempts: int = 40) -> StartGoal:
    """Start pose and goal in free space, at least min_distance apart (straight line)."""
    sx, sy = world.size
    fixed_start = world.start
    fixed_goal = world.goal
    for _ in range(attempts):
        if fixed_start is not None:
            starts = np.tile(np.asarray(fixed_start[:2]), (batch, 1))
        else:
            starts = rng.uniform((0, 0), (sx, sy), size=(batch, 2))
        if fixed_goal is not None:
            goals = np.tile(np.asarray(fixed_goal), (batch, 1))
        else:
            goals = rng.uniform((0, 0), (sx, sy), size=(batch, 2))
        ok = clearance(world, starts, include_moving=True) >= min_clearance
        ok &= clearance(world, goals, include_moving=True) >= min_clearance
        dist = np.linalg.norm(goals - starts, axis=1)
        ok &= (dist >= min_distance) & (dist <= max_distance)
        idx = np.flatnonzero(ok)
        if len(idx):
            i = int(idx[0])
            theta = (fixed_start[2] if fixed_start is not None
                     else float(rng.uniform(-math.pi, math.pi)))
            return StartGoal((float(starts[i, 0]), float(starts[i, 1]), float(theta)),
                             (float(goals[i, 0]), float(goals[i, 1])))
    raise SamplingError(
        f"world '{world.name}' (seed {world.seed}): no start/goal with clearance "
        f'>= {min_clearance} m and distance in [{min_distance}, {max_distance}] m after '
        f'{attempts * batch} tries')
