"""Evasion: keep the commanded motion clear of what moves (the dynamic-obstacle check a
local planner makes; the policy and its observation are unchanged, and stay mapless).

The robot's motion under the command (v, w) is rolled out for `horizon` s, and each object
the scan shows moving (core/motion.py `track`: a small surface matched with the scan two
steps back, faster than MOVING) at its present velocity. The command is kept when the
robot's disc (the task's collision_distance) keeps MARGIN of free space from every moving
object over the roll-out. Otherwise the robot takes the command of a fan (SPEEDS speeds
from 0 to the top one and REVERSE backwards to REVERSE_SHARE of it, x TURNS turn rates
across +-the top one: backing off is the way out of a disc crossing close ahead, which
neither stopping nor turning gives; docs/EXPERIMENTS.md) nearest the commanded one
that keeps that space and, over its first STATIC_HORIZON s, keeps WALL_MARGIN from every
other return within REACH (walls, still objects); when none does, the one of those clear
of the walls that keeps farthest from the movers (getting out of a disc's way, which
standing still does not). Only the scan and odometry are used, never a map.
"""

from __future__ import annotations

import math

import numpy as np

from rl_nav_agent.core.motion import Tracked
from rl_nav_agent.core.shield import scan_points

MOVING = 0.25           # m/s: slower objects are taken to be still (a centroid's jitter)
MARGIN = 0.23           # m of free space kept from a moving object
WALL_MARGIN = 0.01      # m of free space a fan command keeps from the other returns
STATIC_HORIZON = 1.0    # s of a fan command's roll-out checked against the other returns
REACH = 1.5             # m: returns farther never matter to the wall check
BESIDE = 0.15           # m: returns this near a moving object's edge are that object
MIN_RADIUS = 0.1        # m: an object is taken to be at least this large
SAME_SIZE = 0.05        # m: an object whose half chord changed more than this since the
#                         scan it is matched in shows another part of itself (a box's
#                         face coming into view moves its centre): taken to be still
STEP = 0.1              # s between the roll-out's checks
SPEEDS, TURNS = 6, 11
REVERSE, REVERSE_SHARE = 2, 0.5   # speeds backwards, to this share of the top speed


def fan(max_v: float, max_w: float) -> np.ndarray:
    """((SPEEDS + REVERSE) * TURNS, 2) commands (v, w) the robot may take instead."""
    back = REVERSE_SHARE * max_v
    v = np.concatenate([np.linspace(0.0, max_v, SPEEDS),
                        -np.linspace(back / REVERSE, back, REVERSE)])
    w = np.linspace(-max_w, max_w, TURNS)
    return np.stack(np.meshgrid(v, w, indexing='ij'), -1).reshape(-1, 2)


def rollout(commands: np.ndarray, horizon: float):
    """(x, y, t): positions (C, K) of the base under each command (C, 2) at times t (K,),
    from the origin facing +x (the current base frame)."""
    t = np.arange(1, max(int(round(horizon / STEP)), 1) + 1) * STEP
    v, w = commands[:, :1], commands[:, 1:]
    turning = np.abs(w) > 1e-6
    safe_w = np.where(turning, w, 1.0)
    x = np.where(turning, v / safe_w * np.sin(w * t), v * t)
    y = np.where(turning, v / safe_w * (1.0 - np.cos(w * t)), 0.0 * t)
    return x, y, t


def moving(tracked: Tracked):
    """(centres (m, 2), velocities (m, 2), radii (m,)) of the tracked objects that move."""
    speed = np.hypot(tracked.velocities[:, 0], tracked.velocities[:, 1])
    keep = tracked.found & (speed > MOVING) & (np.abs(tracked.grown) <= SAME_SIZE)
    return (tracked.centres[keep], tracked.velocities[keep],
            np.maximum(tracked.radii[keep], MIN_RADIUS))


def evade(v: float, w: float, tracked: Tracked | None, scan: dict, radius: float,
          horizon: float, max_v: float, max_w: float) -> tuple[float, float, bool]:
    """(v, w, changed): the command to take (the module's docstring); radius: the robot's
    disc, m; scan: the LaserScan fields tracked came from."""
    if tracked is None or horizon <= 0:
        return v, w, False
    centres, velocities, radii = moving(tracked)
    if not len(centres):
        return v, w, False
    commands = np.vstack([[v, w], fan(max_v, max_w)])
    x, y, t = rollout(commands, horizon)
    mx = centres[:, 0, None] + velocities[:, 0, None] * t            # (m, K)
    my = centres[:, 1, None] + velocities[:, 1, None] * t
    room = (np.hypot(x[:, None] - mx[None], y[:, None] - my[None])
            - (radius + radii[None, :, None])).min(axis=(1, 2))        # (C,)
    if room[0] >= MARGIN:
        return v, w, False
    clear = clear_of_walls(x, y, t, scan, centres, radii, radius)
    safe = clear & (room >= MARGIN)               # never the command itself: room[0] < MARGIN
    if safe.any():
        distance = np.abs(commands[:, 0] - v) / max(max_v, 1e-9) + np.abs(
            commands[:, 1] - w) / max(max_w, 1e-9)
        i = int(np.argmin(np.where(safe, distance, np.inf)))
    else:
        choice = np.where(clear, room, -np.inf)
        i = int(np.argmax(choice))
        if not math.isfinite(choice[i]):
            return v, w, False
    return float(commands[i, 0]), float(commands[i, 1]), i != 0


def clear_of_walls(x, y, t, scan: dict, centres, radii, radius: float) -> np.ndarray:
    """(C,) whether each roll-out keeps radius + WALL_MARGIN from the scan's points within
    REACH (shield.scan_points) that are not on a moving object, over its first
    STATIC_HORIZON s."""
    points = scan_points(scan['ranges'], scan['angle_min'], scan['angle_increment'],
                         scan['range_min'], scan['range_max'], REACH)
    px, py = points[:, 0], points[:, 1]
    if px.size:
        near = np.hypot(px[:, None] - centres[None, :, 0], py[:, None] - centres[None, :, 1])
        on_mover = (near <= radii.max() + BESIDE).any(axis=1)
        px, py = px[~on_mover], py[~on_mover]
    if not px.size:
        return np.ones(x.shape[0], bool)
    k = max(int(np.searchsorted(t, STATIC_HORIZON + 1e-9)), 1)
    gap = np.hypot(x[:, :k, None] - px[None, None], y[:, :k, None] - py[None, None])
    return gap.min(axis=(1, 2)) >= radius + WALL_MARGIN
