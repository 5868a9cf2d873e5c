"""Differential-drive robot: limits and the command-to-velocity model.

A command (v, w) in base_link (REP-103: v forward m/s, w counter-clockwise rad/s) is
clamped to the velocity limits, to the wheels' speed limit (v +- w * wheel_base / 2), and
reached under the acceleration limits over each physics substep.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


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


def _clip(x, bound):
    # np.minimum/np.maximum: several times cheaper than np.clip on tiny arrays
    return np.minimum(np.maximum(x, -bound), bound)


def clamp_command(cfg: RobotConfig, v: np.ndarray, w: np.ndarray):
    """Clamp commands (arrays of v, w) to velocity and wheel-speed limits."""
    v = _clip(v, cfg.max_linear_velocity)
    w = _clip(w, cfg.max_angular_velocity)
    half = cfg.wheel_base / 2.0
    wheel = np.maximum(np.abs(v - w * half), np.abs(v + w * half))
    scale = cfg.max_wheel_speed / np.maximum(wheel, cfg.max_wheel_speed)
    return v * scale, w * scale


def accelerate(cfg: RobotConfig, v_now, w_now, v_target, w_target, dt: float):
    """Move current velocities toward targets within the acceleration limits over dt."""
    dv = _clip(v_target - v_now, cfg.max_linear_acceleration * dt)
    dw = _clip(w_target - w_now, cfg.max_angular_acceleration * dt)
    return v_now + dv, w_now + dw


def valid_command(v: float, w: float) -> bool:
    """A command is usable only if both components are finite numbers."""
    return math.isfinite(v) and math.isfinite(w)
