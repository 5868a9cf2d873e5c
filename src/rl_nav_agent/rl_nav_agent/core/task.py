"""The navigation task: reward, termination and truncation, and the action mapping.

reward = progress_weight * (previous goal distance - goal distance)
         + goal_reward        when the goal is reached (terminated)
         - collision_penalty  on contact (terminated)
         - step_cost          every step
         - proximity_penalty * max(0, 1 - clearance / proximity_distance)   every step
                              (clearance: the closest lidar sector, m; off when 0)
or, with reward 'sparse' (as in the HER study): 0 when the goal is reached, -1 otherwise,
and - collision_penalty on contact as well.
The action mapping can end in a safety shield (shield_radius > 0, core/shield.py) that
slows the robot where the scan shows it could not stop in time.
Truncation (time limit) is kept apart from termination: learners bootstrap through it.
A collision comes from the simulator's contact signal when it has one, else from the scan
(any valid range closer than collision_distance).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rl_nav_agent.core import shield
from rl_nav_agent.core.outcomes import ABORTED, COLLISION, GOAL, TIMEOUT  # noqa: F401


REWARDS = ('dense', 'sparse')


@dataclass(frozen=True)
class TaskConfig:
    goal_tolerance: float = 0.3        # m
    progress_weight: float = 1.0       # per m of progress
    goal_reward: float = 10.0
    collision_penalty: float = 10.0
    step_cost: float = 0.01
    max_steps: int = 400               # control steps before truncation
    collision_distance: float = 0.2    # m, scan fallback when no contact signal
    max_linear_velocity: float = 0.5   # m/s at action +1
    min_linear_velocity: float = 0.0   # m/s at action -1 (0: no reversing)
    max_angular_velocity: float = 2.0  # rad/s at action +-1
    proximity_penalty: float = 0.0     # per step at clearance 0, falling to 0 at ...
    proximity_distance: float = 0.35   # m of clearance (from the lidar, the base centre)
    reward: str = 'dense'              # 'dense' (above) or 'sparse'
    shield_radius: float = 0.0         # m, the safety shield's protected disc; 0 = off
    shield_deceleration: float = 2.5   # m/s^2 the shield assumes the robot brakes at
    shield_reaction_time: float = 0.1  # s before braking starts (one control step)
    shield_penalty: float = 0.0        # per step, times the share of forward speed it cut

    def __post_init__(self):
        if self.reward not in REWARDS:
            raise ValueError(f"reward must be one of {', '.join(REWARDS)}, got {self.reward!r}")
        shield.validate(self.shield_radius, self.shield_deceleration, self.shield_reaction_time)


@dataclass(frozen=True)
class StepOutcome:
    reward: float
    terminated: bool
    truncated: bool
    outcome: int | None          # one of GOAL, COLLISION, TIMEOUT when the episode ends


def collided_from_scan(ranges, range_min: float, collision_distance: float) -> bool:
    r = np.asarray(ranges, dtype=np.float64)
    if np.any(np.isneginf(r)):
        return True
    finite = r[np.isfinite(r)]
    return bool(finite.size and finite.min() < collision_distance)


def evaluate_step(cfg: TaskConfig, previous_distance: float, distance: float,
                  in_contact: bool, steps: int, clearance: float = math.inf,
                  shield_cut: float = 0.0) -> StepOutcome:
    """Reward and end-of-episode flags for a step that has now been taken `steps` times;
    clearance: distance to the closest obstacle after the step, m (for proximity_penalty);
    shield_cut: the share of the step's forward speed the safety shield took away."""
    reached = distance <= cfg.goal_tolerance
    if cfg.reward == 'sparse':
        reward = 0.0 if reached else -1.0
    else:
        reward = cfg.progress_weight * (previous_distance - distance) - cfg.step_cost
        if cfg.proximity_penalty > 0 and cfg.proximity_distance > 0:
            reward -= cfg.proximity_penalty * max(0.0, 1.0 - clearance / cfg.proximity_distance)
        reward -= cfg.shield_penalty * shield_cut
    if reached:
        return StepOutcome(reward + (cfg.goal_reward if cfg.reward == 'dense' else 0.0),
                           True, False, GOAL)
    if in_contact:
        return StepOutcome(reward - cfg.collision_penalty, True, False, COLLISION)
    if steps >= cfg.max_steps:
        return StepOutcome(reward, False, True, TIMEOUT)
    return StepOutcome(reward, False, False, None)


def action_to_command(cfg: TaskConfig, action) -> tuple[float, float]:
    """Policy action in [-1, 1]^2 -> (v m/s, w rad/s)."""
    a0 = min(max(float(action[0]), -1.0), 1.0)
    a1 = min(max(float(action[1]), -1.0), 1.0)
    if not (math.isfinite(a0) and math.isfinite(a1)):
        return 0.0, 0.0
    v = cfg.min_linear_velocity + (a0 + 1.0) / 2.0 * (cfg.max_linear_velocity
                                                      - cfg.min_linear_velocity)
    return v, a1 * cfg.max_angular_velocity


def shielded_command(cfg: TaskConfig, action, points) -> tuple[float, float, float]:
    """action_to_command, then the safety shield (core/shield.py) when shield_radius > 0;
    points: the step's scan_points. (v, w, the share of v the shield cut, in [0, 1])."""
    v, w = action_to_command(cfg, action)
    if cfg.shield_radius <= 0 or v <= 0:
        return v, w, 0.0
    safe, w = shield.shield_command(v, w, points, cfg.shield_radius, cfg.shield_deceleration,
                                    cfg.shield_reaction_time)
    return safe, w, 1.0 - safe / v
