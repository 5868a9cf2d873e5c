"""What both simulator cores return from reset, and raise when they refuse one."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class ResetResult:
    episode_id: int
    seed: int
    start: tuple[float, float, float]    # x, y, theta in the world (= odom) frame
    goal: tuple[float, float]
    time: float                          # sim time the episode starts at, s
    world: str


class ResetError(ValueError):
    """A reset request cannot be honoured (bad world, start in an obstacle, ...)."""
