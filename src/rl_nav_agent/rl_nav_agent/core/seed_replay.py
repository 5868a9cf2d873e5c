"""Replaying failed training episodes: a curriculum that comes back to the worlds the policy
has not solved yet (a simple form of prioritised level replay, Jiang et al. 2021, with the
failure itself as the score).

Pure. A training seed whose episode ended in a collision or a timeout joins a pool (the
oldest leaves when it is full); each new training episode replays a seed from the pool
with probability `probability`, else takes a fresh one. A replayed seed leaves the pool
when its episode reaches the goal, or after `max_replays` replays without doing so (a seed
the policy cannot yet solve does not hold the pool). Aborted episodes (a reset, a restarted
simulator) say nothing and are not counted. Evaluation seeds are never drawn here.
"""

from __future__ import annotations

import collections
from typing import Callable

import numpy as np

from rl_nav_agent.core import outcomes


class FailedSeedReplay:
    def __init__(self, probability: float, rng: np.random.Generator, pool_size: int = 100,
                 max_replays: int = 4):
        if not 0.0 <= probability <= 1.0:
            raise ValueError(f'replay probability must be in [0, 1], got {probability}')
        if pool_size < 1 or max_replays < 1:
            raise ValueError(f'pool_size and max_replays must be >= 1, got {pool_size} and '
                             f'{max_replays}')
        self.probability, self.rng = probability, rng
        self.pool_size, self.max_replays = pool_size, max_replays
        self.pool: collections.OrderedDict[int, int] = collections.OrderedDict()  # -> replays
        self.replayed = 0               # episodes started from the pool
        self.solved = 0                 # replayed seeds that then reached the goal

    def draw(self, fresh: Callable[[], int]) -> int:
        """The next training seed: one from the pool, or fresh()."""
        if self.probability > 0 and self.rng.random() < self.probability:
            seeds = [s for s, n in self.pool.items() if n < self.max_replays]
            if seeds:
                seed = seeds[int(self.rng.integers(len(seeds)))]
                self.pool[seed] += 1
                self.replayed += 1
                return seed
        return fresh()

    def record(self, seed: int, outcome: int):
        """The outcome of a training episode started with `seed`."""
        if outcome == outcomes.GOAL:
            if seed in self.pool:
                self.solved += self.pool.pop(seed) > 0
        elif outcome in (outcomes.COLLISION, outcomes.TIMEOUT):
            if seed not in self.pool:
                self.pool[seed] = 0
                while len(self.pool) > self.pool_size:
                    self.pool.popitem(last=False)
            elif self.pool[seed] >= self.max_replays:
                del self.pool[seed]     # failed its last replay: given up on
