"""What kind of collision an evaluation episode ended in (issue #30's point 6), so that a
reader sees which ones a policy could have avoided:

    'still obstacle'        the robot drove into a wall or an obstacle that does not move
    'moving obstacle'       it drove into a moving obstacle ahead of it (within 90 degrees)
    'struck from behind'    a moving obstacle ran into it from behind while it drove
    'struck while stopped'  a moving obstacle ran into it while it stood (< STOPPED m/s)

    kind = collision_kind(pose, speed, movers, radius)

pose: the robot's (x, y, yaw) at the contact; speed: its linear speed the step before the
contact, m/s (a simulator stops a robot at the contact itself); movers: (M, 3) x, y, r of
the moving obstacles then. A moving obstacle counts when its surface is within TOUCH of
the robot's footprint; otherwise the contact was with something still.
"""

from __future__ import annotations

import math

import numpy as np

KINDS = ('still obstacle', 'moving obstacle', 'struck from behind', 'struck while stopped')
STOPPED = 0.05       # m/s: slower than this, the robot was standing
TOUCH = 0.05         # m: a moving obstacle this near the footprint took part in the contact


def collision_kind(pose, speed: float, movers, radius: float) -> str:
    movers = np.asarray(movers, float).reshape(-1, 3)
    if len(movers) == 0:
        return KINDS[0]
    dx, dy = movers[:, 0] - pose[0], movers[:, 1] - pose[1]
    gap = np.hypot(dx, dy) - movers[:, 2] - radius
    k = int(np.argmin(gap))
    if gap[k] > TOUCH:
        return KINDS[0]
    if abs(speed) < STOPPED:
        return KINDS[3]
    bearing = math.atan2(dy[k], dx[k]) - pose[2]
    bearing = math.atan2(math.sin(bearing), math.cos(bearing))
    return KINDS[2] if abs(bearing) > math.pi / 2 else KINDS[1]
