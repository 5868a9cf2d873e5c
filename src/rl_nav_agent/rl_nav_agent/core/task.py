"""The navigation task: reward, termination and truncation, and the action mapping.

reward = progress_weight * (previous goal distance - goal distance)
         + goal_reward        when the goal is reached (terminated)
         - collision_penalty  on contact (terminated)
         - step_cost          every step
or, with reward 'sparse' (as in the HER study): 0 when the goal is reached, -1 otherwise,
and - collision_penalty on contact as well.
The action mapping can begin with a turn in place towards the plan (rotate_to_plan > 0,
core/rotation_shim.py: Episode.turn), and end in evasion (evasion_horizon > 0,
core/evasion.py), which turns a command that would meet a moving object within that
horizon into one that keeps clear, and in a safety shield (shield_radius > 0,
core/shield.py) that slows the robot where the scan shows it could not stop in time.
Truncation (time limit) is kept apart from termination: learners bootstrap through it.
A collision comes from the simulator's contact signal when it has one, else from the scan
(any valid range closer than collision_distance).
With progress 'path' (training only), the goal distance of the progress term is the
shortest path's length on the map to the goal (the caller's: Episode.potential, from the
simulator's occupancy grid), where it knows one for both ends of the step; the straight
distance otherwise. A detour out of a dead end then earns what it gains instead of costing
what it turns away; the policy's inputs stay mapless.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, replace

import numpy as np

from rl_nav_agent.core import evasion, shield
from rl_nav_agent.core.outcomes import ABORTED, COLLISION, GOAL, TIMEOUT  # noqa: F401


REWARDS = ('dense', 'sparse')
PROGRESSES = ('straight', 'path')
# the sparse reward's collision penalty: with -1 a step and the dense reward's 10, a crash in
# the first ten steps costs less than any episode that reaches a goal later, and in the
# study most sparse runs learned exactly that (80-100 % collisions). 100 is the discounted
# cost of never arriving (1 / (1 - gamma) at gamma 0.99): a crash is never cheaper than
# wandering on (docs/STUDY.md).
SPARSE_COLLISION_PENALTY = 100.0


@dataclass(frozen=True)
class TaskConfig:
    goal_tolerance: float = 0.3        # m
    progress_weight: float = 1.0       # per m of progress
    goal_reward: float = 10.0
    collision_penalty: float = 10.0
    step_cost: float = 0.01
    max_steps: int = 400               # control steps before truncation
    collision_distance: float = 0.2    # m, scan fallback when no contact signal
    max_linear_velocity: float = 0.5   # m/s at action +1 (action -1: 0, no reversing)
    max_angular_velocity: float = 2.0  # rad/s at action +-1
    reward: str = 'dense'              # 'dense' (above) or 'sparse'
    shield_radius: float = 0.0         # m, the safety shield's protected disc; 0 = off
    shield_deceleration: float = 2.5   # m/s^2 the shield assumes the robot brakes at
    shield_reaction_time: float = 0.1  # s before braking starts (one control step)
    footprint_margin: float = 0.0      # m the robot's radius exceeds the trained one's: the
    #                                    policy sees every scan range this much shorter
    progress: str = 'straight'         # the progress term's distance: 'straight' or 'path'
    evasion_horizon: float = 0.0       # s a command is rolled out against moving objects
    #                                    (core/evasion.py); 0 = off
    rotate_to_plan: float = 0.0        # rad off the heading a plan's steering point makes
    #                                    the robot turn in place (core/rotation_shim.py); 0 = off

    def __post_init__(self):
        if self.reward not in REWARDS:
            raise ValueError(f"reward must be one of {', '.join(REWARDS)}, got {self.reward!r}")
        if self.progress not in PROGRESSES:
            raise ValueError(f"progress must be one of {', '.join(PROGRESSES)}, got "
                             f'{self.progress!r}')
        if self.progress == 'path' and self.reward == 'sparse':
            raise ValueError("progress 'path' needs the dense reward: the sparse one has no "
                             'progress term')
        shield.validate(self.shield_radius, self.shield_deceleration, self.shield_reaction_time)
        if not (math.isfinite(self.evasion_horizon) and 0 <= self.evasion_horizon <= 10):
            raise ValueError('evasion_horizon must be in [0, 10] s, got '
                             f'{self.evasion_horizon!r}')
        if not (math.isfinite(self.rotate_to_plan) and 0 <= self.rotate_to_plan <= math.pi):
            raise ValueError(f'rotate_to_plan must be in [0, pi] rad, got '
                             f'{self.rotate_to_plan!r}')
        if not (math.isfinite(self.footprint_margin) and self.footprint_margin >= 0):
            raise ValueError(f'footprint_margin must be >= 0 m, got {self.footprint_margin!r}')

    @classmethod
    def of_reward(cls, reward: str = 'dense', **fields) -> 'TaskConfig':
        """A TaskConfig whose reward weights are those of its kind: the defaults for 'dense',
        SPARSE_COLLISION_PENALTY for 'sparse' (what agent_node builds: its parameters name
        the kind, not the weights)."""
        if reward == 'sparse':
            fields.setdefault('collision_penalty', SPARSE_COLLISION_PENALTY)
        return cls(reward=reward, **fields)

    @property
    def reward_layout(self) -> str:
        """The reward in a few characters, e.g. 'dense:t0.3p1g10c10s0.01' (reward, then
        goal_tolerance, progress_weight, goal_reward, collision_penalty, step_cost; then
        ':path' with progress along the map's path):
        transitions carry it, so that HER relabels with the reward of the agent that sent
        them (parse_reward_layout is the inverse)."""
        return (f'{self.reward}:t{self.goal_tolerance:.9g}p{self.progress_weight:.9g}'
                f'g{self.goal_reward:.9g}c{self.collision_penalty:.9g}s{self.step_cost:.9g}'
                + (':path' if self.progress == 'path' else ''))


REWARD_LAYOUT = re.compile(r'(?P<reward>[a-z]+):t(?P<goal_tolerance>[^p]+)'
                           r'p(?P<progress_weight>[^g]+)g(?P<goal_reward>[^c]+)'
                           r'c(?P<collision_penalty>[^s]+)s(?P<step_cost>[^:]+)'
                           r'(:(?P<progress>path))?')


def parse_reward_layout(layout: str) -> TaskConfig:
    """The TaskConfig (its reward fields; the rest default) a TaskConfig.reward_layout
    describes; ValueError for a string that is not one."""
    m = REWARD_LAYOUT.fullmatch(layout)
    if m is None:
        raise ValueError(f'not a reward layout: {layout!r}')
    try:
        values = {k: float(v) for k, v in m.groupdict().items()
                  if k not in ('reward', 'progress')}
        if not all(math.isfinite(v) for v in values.values()):
            raise ValueError('a value is not finite')
        return replace(TaskConfig(), reward=m['reward'], progress=m['progress'] or 'straight',
                       **values)
    except ValueError as exc:
        raise ValueError(f'not a reward layout: {layout!r} ({exc})') from None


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
                  in_contact: bool, steps: int, progress: float | None = None) -> StepOutcome:
    """Reward and end-of-episode flags for a step that has now been taken `steps` times.
    progress: the step's progress toward the goal, m, when not previous_distance -
    distance (along the map's path, with progress 'path')."""
    reached = distance <= cfg.goal_tolerance
    if cfg.reward == 'sparse':
        reward = 0.0 if reached else -1.0
    else:
        gained = previous_distance - distance if progress is None else progress
        reward = cfg.progress_weight * gained - cfg.step_cost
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
    v = (a0 + 1.0) / 2.0 * cfg.max_linear_velocity
    return v, a1 * cfg.max_angular_velocity


def shielded_command(cfg: TaskConfig, action, points, tracked=None, scan=None,
                     turn: int = 0) -> tuple[float, float]:
    """action_to_command, or a turn in place at the top turn rate when turn (Episode.turn,
    core/rotation_shim.py) is -1 or +1; then evasion (core/evasion.py) when evasion_horizon
    > 0, then the safety shield (core/shield.py) when shield_radius > 0; points: the
    step's scan_points; tracked, scan: the step's tracked objects (Episode.tracked) and its
    LaserScan fields. (v, w)."""
    v, w = action_to_command(cfg, action)
    if turn:
        v, w = 0.0, math.copysign(cfg.max_angular_velocity, turn)
    if cfg.evasion_horizon > 0 and tracked is not None:
        v, w, _ = evasion.evade(v, w, tracked, scan, cfg.collision_distance,
                                cfg.evasion_horizon, cfg.max_linear_velocity,
                                cfg.max_angular_velocity)
    if cfg.shield_radius <= 0 or v <= 0:
        return v, w
    return shield.shield_command(v, w, points, cfg.shield_radius, cfg.shield_deceleration,
                                 cfg.shield_reaction_time)
