"""How close to being struck the robot is: a time-to-collision term for the reward.

Per sector, the gap to its nearest surface (the sector distance less the collision
distance) over the speed at which that surface comes closer by its own motion
(core/motion.py's closing speed, the robot's motion taken out: a still wall is no danger
however the robot drives at it; counting the robot's own speed too was measured worse,
docs/EXPERIMENTS.md). The danger is 1 - (the shortest such time) / horizon, clipped to
[0, 1]: 0 when nothing would meet the robot within the horizon, 1 at contact. Standing
in a mover's path is then dangerous before the impact is, which the collision penalty
alone only says afterwards (the velocity-obstacle reward of DRL-VO, arXiv 2301.06512, in
a form computed from the agent's own inputs). Pure NumPy.
"""

from __future__ import annotations

import numpy as np

# m/s: closing speeds below this are the reading's noise (core/motion.py), not motion
NOISE = 0.05


def danger(distances, closing, horizon: float, collision_distance: float) -> float:
    """distances: each sector's nearest surface, m; closing: how fast it came closer, m/s
    (negative = closer, core/motion.py's sign). In [0, 1]."""
    d = np.asarray(distances, np.float64)
    approach = -np.asarray(closing, np.float64)
    approach = np.where(approach > NOISE, approach, 0.0)
    gap = np.maximum(d - collision_distance, 0.0)
    with np.errstate(divide='ignore', invalid='ignore'):
        ttc = np.where(approach > 0, gap / approach, np.inf)
    shortest = float(np.min(ttc)) if ttc.size else np.inf
    return float(min(max(1.0 - shortest / horizon, 0.0), 1.0))
