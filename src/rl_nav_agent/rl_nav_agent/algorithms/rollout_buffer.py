"""Rollout buffer for on-policy learners: trajectories of one policy version, GAE.

Generalised advantage estimation (Schulman et al. 2016), per robot trajectory:
  delta_t = r_t + gamma * V(s_{t+1}) * (1 - terminated_t) - V(s_t)
  A_t     = delta_t + gamma * lambda * (1 - done_t) * A_{t+1}
where done_t = terminated_t or truncated_t ends the recursion. A truncated step still
bootstraps from V(s_{t+1}) (its next_observation is a real state); only a terminated one
does not. Returns are A_t + V(s_t).
"""

from __future__ import annotations

import numpy as np


def gae(rewards, values, next_values, terminated, truncated, gamma: float, lam: float):
    """Advantages and returns of one time-ordered trajectory segment (numpy arrays)."""
    rewards = np.asarray(rewards, np.float64)
    values = np.asarray(values, np.float64)
    next_values = np.asarray(next_values, np.float64)
    terminated = np.asarray(terminated, bool)
    done = terminated | np.asarray(truncated, bool)
    adv = np.zeros_like(rewards)
    last = 0.0
    for t in range(len(rewards) - 1, -1, -1):
        delta = rewards[t] + gamma * next_values[t] * (not terminated[t]) - values[t]
        last = delta + gamma * lam * (not done[t]) * last
        adv[t] = last
    return adv, adv + values


class RolloutBuffer:
    """Collects transitions per robot until `n_steps` are held."""

    def __init__(self, n_steps: int):
        self.n_steps = n_steps
        self.clear()

    def clear(self):
        self.streams = {}
        self.count = 0

    def add(self, robot: str, obs, act, log_prob: float, reward: float, next_obs,
            terminated: bool, truncated: bool):
        self.streams.setdefault(robot, []).append(
            (np.asarray(obs, np.float32), np.asarray(act, np.float32), float(log_prob),
             float(reward), np.asarray(next_obs, np.float32), bool(terminated),
             bool(truncated)))
        self.count += 1

    def __len__(self) -> int:
        return self.count

    def full(self) -> bool:
        return self.count >= self.n_steps

    def segments(self):
        """Per robot: dict of stacked arrays in time order. A stream's last transition may
        not end its episode: that cut is treated as a truncation (bootstrapped)."""
        for robot, rows in self.streams.items():
            obs, act, logp, rew, nxt, term, trunc = map(np.array, zip(*rows))
            trunc = trunc.copy()
            trunc[-1] = trunc[-1] or not term[-1]
            yield robot, {'obs': obs.astype(np.float32), 'act': act.astype(np.float32),
                          'log_prob': logp.astype(np.float32), 'rew': rew,
                          'next_obs': nxt.astype(np.float32), 'terminated': term,
                          'truncated': trunc}
