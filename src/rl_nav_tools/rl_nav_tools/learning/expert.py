"""A map-aware expert for demonstrations: the shortest path on the world's static map
(rl_nav_sim.environment.planning.CostToGo) followed by a pure-pursuit controller.

It knows the map and the robot's pose, which the learned policy never gets: it only makes
the demonstrations that warm-start training (rl_nav_tools/learning/demonstrations.py). Its actions
are in the policy's own action space ([-1, 1]^2 through core/task.action_to_command), so
its transitions are the agent's transitions.

Among moving obstacles it also knows where each one is and how fast it goes. Before it
takes the path's command it rolls the robot out for `horizon` s under that command and
under a fan of others (speeds x turn rates), the obstacles at their present velocities;
it keeps the path's command when that keeps `mover_margin` of free space from every one,
else it takes the fan's command that does and ends nearest the goal by the map's cost to
go, and when none does, the one that keeps farthest from them (getting out of the way).
A command of the fan must also keep the robot off the static map's walls.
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
    horizon: float = 2.0              # s the robot and the moving obstacles are rolled out
    rollout_dt: float = 0.1           # s between the roll-out's checks
    mover_margin: float = 0.15        # m of free space kept from a moving obstacle
    wall_margin: float = 0.03         # m of static clearance a fan command must keep
    speeds: int = 5                   # the fan: speeds from 0 to the top one
    turns: int = 9                    # the fan: turn rates across +-max_angular_velocity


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
        self.radius = 0.0
        v = np.linspace(0.0, task_cfg.max_linear_velocity, cfg.speeds)
        w = np.linspace(-task_cfg.max_angular_velocity, task_cfg.max_angular_velocity,
                        cfg.turns)
        self.fan = np.stack(np.meshgrid(v, w, indexing='ij'), -1).reshape(-1, 2)
        self.avoided = 0            # steps on which the path's command was set aside

    def plan(self, world, goal, radius: float) -> bool:
        """Prepare for a new episode; False if the goal cannot be reached from anywhere."""
        self.field, self.radius = CostToGo(world, goal, radius), float(radius)
        return bool(np.isfinite(self.field.field).sum() > 1)

    def act(self, pose, movers=None) -> np.ndarray:
        """Action for the robot at pose (x, y, yaw) in the world frame; movers: the moving
        obstacles now, (M, 5) x, y, vx, vy, r (Arena.moving_states), if any."""
        v, w = self.path_command(pose)
        if movers is not None and len(movers):
            v, w = self.give_way(pose, np.asarray(movers, float), v, w)
        return command_to_action(self.task_cfg, v, w)

    def give_way(self, pose, movers: np.ndarray, v: float, w: float) -> tuple[float, float]:
        """The command to take among movers: (v, w) if its roll-out keeps mover_margin
        from every one, else the fan's choice (the module's docstring)."""
        cfg = self.cfg
        commands = np.vstack([[v, w], self.fan])
        t = np.arange(1, int(round(cfg.horizon / cfg.rollout_dt)) + 1) * cfg.rollout_dt
        x, y, yaw = pose
        cv, cw = commands[:, :1], commands[:, 1:]
        heading = yaw + cw * t
        turning = np.abs(cw) > 1e-6
        safe_w = np.where(turning, cw, 1.0)
        px = x + np.where(turning, cv / safe_w * (np.sin(heading) - math.sin(yaw)),
                          cv * t * math.cos(yaw))
        py = y + np.where(turning, -cv / safe_w * (np.cos(heading) - math.cos(yaw)),
                          cv * t * math.sin(yaw))                       # (C, K) each
        mx = movers[:, 0, None] + movers[:, 2, None] * t                 # (M, K)
        my = movers[:, 1, None] + movers[:, 3, None] * t
        gap = np.hypot(px[:, None, :] - mx[None], py[:, None, :] - my[None]) \
            - (self.radius + movers[None, :, 4, None])                  # (C, M, K)
        room = gap.min(axis=(1, 2))
        if room[0] >= cfg.mover_margin:
            return v, w
        self.avoided += 1
        field = self.field
        i = np.clip(np.floor(px / field.resolution).astype(int), 0, field.shape[0] - 1)
        j = np.clip(np.floor(py / field.resolution).astype(int), 0, field.shape[1] - 1)
        walls = field.clearance[i, j].min(axis=1) >= self.radius + cfg.wall_margin
        walls[0] = True                                  # the path's own command
        safe = walls & (room >= cfg.mover_margin)
        if safe.any():
            cost = np.where(safe, field.field[i[:, -1], j[:, -1]], np.inf)
            if np.isfinite(cost).any():
                best = int(np.argmin(cost))
            else:
                best = int(np.argmax(np.where(safe, room, -np.inf)))
        else:
            best = int(np.argmax(np.where(walls, room, -np.inf)))
        return float(commands[best, 0]), float(commands[best, 1])

    def path_command(self, pose) -> tuple[float, float]:
        """(v, w): pure pursuit of the static map's shortest path."""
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
        return v, w
