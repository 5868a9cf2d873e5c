"""Turning in place towards the plan, as Nav2's RotationShimController does in front of its
controller: while the policy steers along a plan, a steering point more than `angle` off
the robot's heading makes the command a turn in place towards it at the top turn rate,
until the point lies within half that angle; then the policy drives again.

Why (issue #30): at a maze's dead end a plan on the robot's own scans turns back on
itself, and a policy trained for goals in the open drives a wide arc round to the new
direction, at full speed, metres of the episode's 40 s (docs/EXPERIMENTS.md). A turn
starts only in the clear, with no return nearer than START_CLEARANCE: next to an obstacle
the policy turns away from it, the shim back towards the plan, by turns, until the robot
touched it (forests: 98 -> 92 % success without this).

    turn = turn_direction(pose, steer, angle, turning, nearest_return(scan))
    # -1, 0 or +1: turn in place that way (turning: the last step's; 0 if it had none)

Pure; Episode.observe keeps the state (Episode.turn), core/task.py's shielded_command
turns it into the command before evasion and the shield see it.
"""

from __future__ import annotations

import math

import numpy as np

RELEASE = 0.5            # the share of `angle` within which the policy drives again
START_CLEARANCE = 0.5    # m: a turn starts only with no return of the scan nearer


def turn_direction(pose, steer, angle: float, turning: int, nearest: float = math.inf) -> int:
    """+1 (left) or -1 (right) to turn in place towards steer, 0 to let the policy drive.
    pose: (x, y, yaw); steer: the plan's steering point, None without a plan (the policy
    steers to its goal itself); angle: rad beyond which a turn starts, 0 = off; turning:
    the direction of the turn under way, 0 if none (a turn goes on until the point lies
    within RELEASE * angle: no chatter at the threshold); nearest: the scan's nearest
    return, m (nearest_return)."""
    if angle <= 0 or steer is None:
        return 0
    bearing = math.atan2(steer[1] - pose[1], steer[0] - pose[0]) - pose[2]
    bearing = (bearing + math.pi) % (2 * math.pi) - math.pi
    if turning and abs(bearing) > RELEASE * angle:
        return turning
    if abs(bearing) > angle and nearest >= START_CLEARANCE:
        return 1 if bearing > 0 else -1
    return 0


def nearest_return(scan: dict) -> float:
    """The scan's nearest valid range (REP-117: finite, from range_min on), m; inf for none."""
    r = np.asarray(scan['ranges'], np.float64)
    valid = r[np.isfinite(r) & (r >= scan['range_min'])]
    return float(valid.min()) if valid.size else math.inf
