"""Replay buffer for off-policy learners: a fixed-size ring of transitions in numpy.

Each transition carries the discount of its bootstrap, gamma^m for a transition that sums
m rewards (n-step returns, nstep.py; m = 1 otherwise), so one buffer holds both.
"""

from __future__ import annotations

import numpy as np
import torch


def discount_of(batch: dict, gamma: float):
    """The batch's per-transition bootstrap discounts (gamma^m), or gamma for batches that
    carry none."""
    return batch['discount'] if 'discount' in batch else gamma


def _committed(shape) -> np.ndarray:
    array = np.empty(shape, np.float32)
    array.fill(0.0)
    return array


class ReplayBuffer:
    def __init__(self, obs_dim: int, act_dim: int, capacity: int, seed: int = 0,
                 gamma: float = 0.99):
        if capacity < 1:
            raise ValueError(f'replay capacity must be >= 1, got {capacity}')
        self.capacity = capacity
        # committed up front (written, not just mapped): the memory a buffer_size costs is
        # taken at start, so an oversized buffer fails then and not hours into a run, and
        # the trainer's resident memory stays flat as the buffer fills
        self.obs = _committed((capacity, obs_dim))
        self.next_obs = _committed((capacity, obs_dim))
        self.act = _committed((capacity, act_dim))
        self.rew = _committed(capacity)
        self.terminated = _committed(capacity)
        self.discount = np.full(capacity, gamma, np.float32)
        self.gamma = gamma
        self.size = 0
        self.pos = 0
        self.rng = np.random.default_rng(seed)

    def __len__(self):
        return self.size

    def add(self, obs, act, reward, next_obs, terminated: bool, discount: float | None = None):
        """Store one transition. Only `terminated` stops bootstrapping: a truncated step's
        next_obs is a real state whose value the target still uses. discount: of the
        bootstrap, gamma^m (None = gamma)."""
        i = self.pos
        self.obs[i] = obs
        self.act[i] = act
        self.rew[i] = reward
        self.next_obs[i] = next_obs
        self.terminated[i] = float(terminated)
        self.discount[i] = self.gamma if discount is None else discount
        self.pos = (i + 1) % self.capacity
        self.size = min(self.size + 1, self.capacity)

    def sample(self, batch_size: int) -> dict:
        if self.size == 0:
            raise ValueError('cannot sample from an empty replay buffer')
        idx = self.rng.integers(0, self.size, size=batch_size)
        keys = ('obs', 'act', 'rew', 'next_obs', 'terminated', 'discount')
        return {k: torch.from_numpy(getattr(self, k)[idx]) for k in keys}
