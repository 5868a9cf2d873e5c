"""Running mean and variance of observations (parallel Welford / Chan et al.)."""

from __future__ import annotations

import numpy as np


class RunningMeanStd:
    def __init__(self, dim: int, clip: float = 10.0):
        self.mean = np.zeros(dim, np.float64)
        self.var = np.ones(dim, np.float64)
        self.count = 1e-4
        self.clip = clip

    def update(self, x: np.ndarray):
        x = np.asarray(x, np.float64).reshape(-1, len(self.mean))
        b_mean, b_var, b_count = x.mean(0), x.var(0), len(x)
        delta = b_mean - self.mean
        total = self.count + b_count
        self.mean = self.mean + delta * b_count / total
        m2 = self.var * self.count + b_var * b_count + delta ** 2 * self.count * b_count / total
        self.var = m2 / total
        self.count = total

    def normalise(self, x: np.ndarray) -> np.ndarray:
        return np.clip((x - self.mean) / np.sqrt(self.var + 1e-8), -self.clip,
                       self.clip).astype(np.float32)

    def state(self) -> dict:
        return {'mean': self.mean.tolist(), 'var': self.var.tolist(), 'count': self.count}

    def load(self, state: dict):
        self.mean = np.asarray(state['mean'], np.float64)
        self.var = np.asarray(state['var'], np.float64)
        self.count = float(state['count'])
