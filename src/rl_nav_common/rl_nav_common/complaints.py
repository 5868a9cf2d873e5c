"""Warnings about bad input, throttled per kind: a flood of one kind of bad message is
logged every `period` seconds (with how many were not shown), and never hides a different
kind. rclpy's own throttling is per call site, which would.

    complaints = Complaints(node.get_logger())            # warnings (errors: error=True)
    complaints.warn(('scan', 'no beams'), 'scan: no beams: skipped')

It takes the logger, not a bound method: rclpy refuses one call site logging at two
severities, so each severity has its own line here.
"""

from __future__ import annotations

import math
import time
from typing import Callable, Hashable


def kind_of(*parts: str) -> tuple:
    """A throttle key for a message: its words without the numbers in them, so that
    'stamp 3.1 s ...' and 'stamp 4.7 s ...' are one kind and different problems are not."""
    return tuple(''.join(c for c in str(p) if c.isalpha())[:40] for p in parts)


class Complaints:
    def __init__(self, logger, period: float = 5.0, error: bool = False,
                 clock: Callable[[], float] = time.monotonic):
        self.logger, self.period, self.error, self.clock = logger, period, error, clock
        self._seen: dict[Hashable, tuple[float, int]] = {}
        self.count = 0

    def warn(self, kind: Hashable, text: str) -> bool:
        """Log text unless this kind was logged less than `period` ago; True if logged."""
        self.count += 1
        now = self.clock()
        last, hidden = self._seen.get(kind, (-math.inf, 0))
        if now - last < self.period:
            self._seen[kind] = (last, hidden + 1)
            return False
        self._seen[kind] = (now, 0)
        text += f' ({hidden} more like it since the last such warning)' if hidden else ''
        if self.error:
            self.logger.error(text)
        else:
            self.logger.warning(text)
        return True
