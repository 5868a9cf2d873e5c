"""n-step returns for off-policy learners (Sutton & Barto 7.1; used by Rainbow, D4PG):
each stored transition sums up to n rewards of one robot's consecutive steps,

    R = r_t + gamma r_{t+1} + ... + gamma^{m-1} r_{t+m-1},   bootstrap gamma^m Q(s_{t+m}),

with m = n, or fewer where the episode ended (terminated: no bootstrap; truncated: a
bootstrap from the real state reached) or the publisher's sequence has a gap (a lost or
restarted stream: nothing is chained across it). Pure; one NStep per publisher.
"""

from __future__ import annotations

import collections


class NStep:
    def __init__(self, n: int, gamma: float):
        if n < 1:
            raise ValueError(f'n_step must be >= 1, got {n}')
        self.n, self.gamma = n, gamma
        self.window = collections.deque()
        self.last_sequence = None

    def add(self, sequence: int, obs, act, reward: float, next_obs, terminated: bool,
            truncated: bool) -> list:
        """The transitions ready to store, each (obs, act, R, next_obs, terminated,
        discount), oldest first."""
        out = []
        if self.last_sequence is not None and sequence != self.last_sequence + 1:
            out += self.flush()                 # a gap: the chain is broken
        self.last_sequence = sequence
        self.window.append((obs, act, float(reward), next_obs, bool(terminated)))
        if terminated or truncated:
            out += self.flush()
        elif len(self.window) == self.n:
            out.append(self._head())
            self.window.popleft()
        return out

    def flush(self) -> list:
        """Everything held, as shorter n-step transitions (the stream ended or broke)."""
        out = []
        while self.window:
            out.append(self._head())
            self.window.popleft()
        return out

    def _head(self):
        obs, act = self.window[0][0], self.window[0][1]
        ret, discount = 0.0, 1.0
        for _, _, reward, next_obs, terminated in self.window:
            ret += discount * reward
            discount *= self.gamma
            if terminated:
                break
        return obs, act, ret, next_obs, terminated, discount
