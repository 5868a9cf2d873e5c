"""How close to being struck the robot is: a time-to-collision term for the reward.

Per sector, the gap to its nearest surface (the sector distance less the collision
distance) over the speed at which that surface comes closer: the surface's own closing
speed (core/motion.py, the robot's motion taken out) and, with own=True, the robot's
forward speed along the sector's bearing as well. The danger is 1 - (the shortest such
time) / horizon, clipped to [0, 1]: 0 when nothing would meet the robot within the horizon,
1 at contact. Standing in a mover's path is then dangerous before the impact is, which the
collision penalty alone only says afterwards (the velocity-obstacle reward of DRL-VO,
arXiv 2301.06512, in a form computed from the agent's own inputs). Pure NumPy.
"""

from __future__ import annotations

import numpy as np

# m/s: closing speeds below this are the reading's noise (core/motion.py), not motion
NOISE = 0.05


def sector_bearings(sectors: int, fov: float) -> np.ndarray:
    """The bearing of each sector's centre, rad (sectors over fov, centred ahead)."""
    return -fov / 2 + (np.arange(sectors) + 0.5) * fov / sectors


def danger(distances, closing, horizon: float, collision_distance: float,
           own_speed: float = 0.0, bearings=None) -> float:
    """distances: each sector's nearest surface, m; closing: how fast it came closer, m/s
    (negative = closer, core/motion.py's sign); own_speed: the robot's forward speed, m/s,
    counted along bearings (rad) when given. In [0, 1]."""
    d = np.asarray(distances, np.float64)
    approach = -np.asarray(closing, np.float64)
    approach = np.where(approach > NOISE, approach, 0.0)
    if bearings is not None and own_speed > 0:
        approach = approach + np.maximum(own_speed * np.cos(bearings), 0.0)
    gap = np.maximum(d - collision_distance, 0.0)
    with np.errstate(divide='ignore', invalid='ignore'):
        ttc = np.where(approach > 0, gap / approach, np.inf)
    shortest = float(np.min(ttc)) if ttc.size else np.inf
    return float(min(max(1.0 - shortest / horizon, 0.0), 1.0))
