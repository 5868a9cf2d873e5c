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


def point_segment_distance(points: np.ndarray, segments: np.ndarray) -> np.ndarray:
    """(P, S) distances from points (P, 2) to segments (S, 4). Written per coordinate: (P, S)
    arrays only, no reductions over a trailing axis of two (a room's planning grid is
    10^4 points against 10^2 segments, for every demonstration episode)."""
    ax, ay = segments[:, 0], segments[:, 1]
    dx, dy = segments[:, 2] - ax, segments[:, 3] - ay
    length2 = np.maximum(dx * dx + dy * dy, 1e-18)
    rx, ry = points[:, 0:1] - ax, points[:, 1:2] - ay
    t = np.clip((rx * dx + ry * dy) / length2, 0.0, 1.0)
    ex, ey = rx - t * dx, ry - t * dy
    return np.sqrt(ex * ex + ey * ey)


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
        best = np.minimum(best, point_segment_distance(points, segs).min(axis=1))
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
        dx = points[:, 0:1] - circles[None, :, 0]     # per coordinate, as above
        dy = points[:, 1:2] - circles[None, :, 1]
        d = np.sqrt(dx * dx + dy * dy) - circles[None, :, 2]
        best = np.minimum(best, np.maximum(d, 0.0).min(axis=1))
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
