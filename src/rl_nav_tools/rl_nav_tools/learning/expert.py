"""A map-aware expert for demonstrations: the shortest path on the world's static map
(rl_nav_sim.environment.planning.CostToGo) followed by a pure-pursuit controller.

It knows the map and the robot's pose, which the learned policy never gets: it only makes
the demonstrations that warm-start training (rl_nav_tools/learning/demonstrations.py). Its actions
are in the policy's own action space ([-1, 1]^2 through core/task.action_to_command), so
its transitions are the agent's transitions.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rl_nav_agent.core.task import TaskConfig
from rl_nav_sim.environment.planning import CostToGo


@dataclass(frozen=True)
class ExpertConfig:
    lookahead_cells: int = 3          # pure-pursuit target: this many cells down the path
    turn_gain: float = 3.0            # w = gain * heading error (rad/s per rad), clipped
    slow_angle: float = 1.0           # |heading error| at which v falls to 0, rad


def command_to_action(cfg: TaskConfig, v: float, w: float) -> np.ndarray:
    """Inverse of core/task.action_to_command (clipped into [-1, 1]^2)."""
    span = cfg.max_linear_velocity
    a0 = 2.0 * v / span - 1.0 if span > 0 else 1.0
    a1 = w / cfg.max_angular_velocity
    return np.clip(np.array([a0, a1], np.float32), -1.0, 1.0)


class Expert:
    def __init__(self, task_cfg: TaskConfig = TaskConfig(), cfg: ExpertConfig = ExpertConfig()):
        self.task_cfg, self.cfg = task_cfg, cfg
        self.field: CostToGo | None = None

    def plan(self, world, goal, radius: float) -> bool:
        """Prepare for a new episode; False if the goal cannot be reached from anywhere."""
        self.field = CostToGo(world, goal, radius)
        return bool(np.isfinite(self.field.field).sum() > 1)

    def act(self, pose) -> np.ndarray:
        """Action for the robot at pose (x, y, yaw) in the world frame."""
        x, y, yaw = pose
        gx, gy = self.field.goal
        path = self.field.descend((x, y), self.cfg.lookahead_cells)
        tx, ty = path[-1] if len(path) > 1 else (gx, gy)
        if math.hypot(gx - x, gy - y) < self.cfg.lookahead_cells * self.field.resolution:
            tx, ty = gx, gy
        error = math.atan2(ty - y, tx - x) - yaw
        error = math.atan2(math.sin(error), math.cos(error))
        w = max(-self.task_cfg.max_angular_velocity,
                min(self.task_cfg.max_angular_velocity, self.cfg.turn_gain * error))
        v = self.task_cfg.max_linear_velocity * max(0.0, 1.0 - abs(error) / self.cfg.slow_angle)
        return command_to_action(self.task_cfg, v, w)
