"""Differential-drive robot: limits and the command-to-velocity model.

A command (v, w) in base_link (REP-103: v forward m/s, w counter-clockwise rad/s) is
clamped to the velocity limits, to the wheels' speed limit (v +- w * wheel_base / 2), and
reached under the acceleration limits over each physics substep.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class RobotConfig:
    radius: float = 0.18                 # m, circular footprint
    wheel_base: float = 0.16             # m, distance between the wheels
    max_linear_velocity: float = 0.5     # m/s (|v|)
    max_angular_velocity: float = 2.0    # rad/s (|w|)
    max_wheel_speed: float = 0.7         # m/s, each wheel's rim speed
    max_linear_acceleration: float = 2.5   # m/s^2
    max_angular_acceleration: float = 10.0  # rad/s^2
    mass: float = 10.0                   # kg (contacts with moving obstacles)

    def __post_init__(self):
        for name in ('radius', 'wheel_base', 'max_linear_velocity', 'max_angular_velocity',
                     'max_wheel_speed', 'max_linear_acceleration',
                     'max_angular_acceleration', 'mass'):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ValueError(f'robot {name} must be a finite number > 0, got {value!r}')


def clamp_command(cfg: RobotConfig, v: float, w: float) -> tuple[float, float]:
    """Clamp a command to the velocity limits, then scale it (keeping its curvature) so
    that neither wheel exceeds max_wheel_speed."""
    v = min(max(v, -cfg.max_linear_velocity), cfg.max_linear_velocity)
    w = min(max(w, -cfg.max_angular_velocity), cfg.max_angular_velocity)
    half = cfg.wheel_base / 2.0
    wheel = max(abs(v - w * half), abs(v + w * half))
    if wheel > cfg.max_wheel_speed:
        scale = cfg.max_wheel_speed / wheel
        v, w = v * scale, w * scale
    return v, w


def accelerate(cfg: RobotConfig, v_now: float, w_now: float, v_target: float,
               w_target: float, dt: float) -> tuple[float, float]:
    """Move the current velocities toward the targets within the acceleration limits."""
    dv_max = cfg.max_linear_acceleration * dt
    dw_max = cfg.max_angular_acceleration * dt
    return (v_now + min(max(v_target - v_now, -dv_max), dv_max),
            w_now + min(max(w_target - w_now, -dw_max), dw_max))


def valid_command(v: float, w: float) -> bool:
    """A command is usable only if both components are finite numbers."""
    return math.isfinite(v) and math.isfinite(w)
