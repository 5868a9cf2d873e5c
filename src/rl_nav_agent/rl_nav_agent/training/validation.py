"""What may enter a learner: a transition whose arrays have the learner's shapes and whose
every value is finite. The one check used for transitions from topics and from bags."""

from __future__ import annotations

import numpy as np


def usable(obs_dim: int, act_dim: int, obs, act, reward, next_obs, log_prob=0.0):
    """(obs, act, next_obs) as float32 arrays if their shapes fit and every value (reward
    and log-prob too) is finite, else None."""
    obs, next_obs = np.asarray(obs, np.float32), np.asarray(next_obs, np.float32)
    act = np.asarray(act, np.float32)
    if (obs.shape != (obs_dim,) or next_obs.shape != (obs_dim,) or act.shape != (act_dim,)
            or not np.isfinite(reward) or not np.isfinite(log_prob)
            or not (np.all(np.isfinite(obs)) and np.all(np.isfinite(next_obs))
                    and np.all(np.isfinite(act)))):
        return None
    return obs, act, next_obs
