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


def why_unusable(obs_dim: int, act_dim: int, obs, act, reward, next_obs,
                 log_prob=0.0) -> str:
    """The reason usable() refuses a transition, for the log ('' when it is usable)."""
    sizes = (len(obs), len(act), len(next_obs))
    if sizes != (obs_dim, act_dim, obs_dim):
        return (f'observation, action, next observation of {sizes[0]}, {sizes[1]}, '
                f'{sizes[2]} values (this learner takes {obs_dim}, {act_dim}, {obs_dim})')
    for name, values in (('reward', [reward]), ('log-prob', [log_prob]), ('observation', obs),
                         ('action', act), ('next observation', next_obs)):
        if not np.all(np.isfinite(np.asarray(values, np.float64))):
            return f'non-finite {name}'
    return ''
