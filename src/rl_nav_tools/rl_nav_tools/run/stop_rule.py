"""The demo's early stop: the training target must hold in disjoint windows of episodes.

The demo checks the rolling rates of the last `window` training episodes every few seconds.
Stopping at the first check where they meet the target selects on noise: a policy at 92 %
passes a 100-episode window now and then, and its held-out evaluation then falls short.
`StopRule` stops only when the target holds now and also held at the last check at least
one window earlier, for each of `windows - 1` earlier windows: every one of
`windows x window` episodes is counted in some window that met the target.
`windows = 1` is the old rule.
"""

from __future__ import annotations


class StopRule:
    def __init__(self, target_success: float, target_collision: float, window: int,
                 windows: int = 2):
        if window < 1 or windows < 1:
            raise ValueError(f'window ({window}) and windows ({windows}) must be at least 1')
        self.target_success, self.target_collision = target_success, target_collision
        self.window, self.windows = window, windows
        self.history = []               # (episodes at the check, the target held)

    def update(self, episodes: int, success: float, collision: float) -> bool:
        """Record a check (the rates of the last `window` episodes, after `episodes`
        episodes in all); True when the demo should stop."""
        held = (episodes >= self.window and success >= self.target_success
                and collision <= self.target_collision)
        self.history.append((episodes, held))
        if not held:
            return False
        for k in range(1, self.windows):
            earlier = [h for e, h in self.history if e <= episodes - k * self.window]
            if not earlier or not earlier[-1]:
                return False
        return True
