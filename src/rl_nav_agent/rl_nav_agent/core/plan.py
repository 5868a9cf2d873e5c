"""A global plan for the mapless policy: planned on an occupancy grid (a map's, or the one
the robot builds from its own scans: core/scan_map.py), followed by a subgoal in the
bearing of the point a lookahead distance along it, shown at the path's remaining length.

    planner = GridPlanner(cells, origin, map_resolution, robot_radius)
    problem = planner.set_goal((x, y))       # None, or why there is no plan to that goal
    points = planner.plan((x, y))            # (n, 2) from the cell under the robot to the goal

    metres = planner.path_distance((x, y))   # the shortest path's length to the goal

    follower = PlanFollower(lookahead=1.5, timeout_ns=3_000_000_000)
    follower.take(points, stamp_ns)
    steer = follower.subgoal(pose, goal, now_ns, since_ns)   # None: stale, made before
    #                               the episode began (since_ns), for another goal, or left

Pure NumPy: planner_node runs the first on the map message (or on its scan map), the agent
the second on the plan message; the in-process task (rl_nav_tools/learning/nav_task.py)
runs both the same way. path_field makes the planner whose path_distance the reward's
progress 'path' reads (core/task.py), in agent_node from the map message and in the
in-process task from the simulator's occupancy grid.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from rl_nav_common.grid_paths import cost_field, descend, grid_clearance

OCCUPIED_AT = 50           # map values from this up are obstacles; -1 (unknown) is free
END_TOLERANCE = 0.3        # m: a plan ends within this of the goal it is for
MAX_DEVIATION = 1.0        # m: a robot farther than this from its plan is not following it


class GridPlanner:
    """Shortest paths on an occupancy grid (nav_msgs/OccupancyGrid's layout: cells[row j,
    column i], the cell at origin + ((i, j) + 0.5) * resolution) for a disc robot, at
    `resolution` (the map's cells are max-pooled up to it), keeping `preferred_clearance`
    where the room allows. The cost field is computed once per goal: plans from any start
    to it are then a descent (cheap)."""

    def __init__(self, cells: np.ndarray, origin, map_resolution: float, radius: float,
                 resolution: float = 0.1, margin: float = 0.06,
                 preferred_clearance: float = 0.45, clearance_weight: float = 3.0):
        cells = np.asarray(cells)
        if cells.ndim != 2 or cells.size == 0:
            raise ValueError(f'map cells must be a non-empty 2-D grid, got shape {cells.shape}')
        if not (map_resolution > 0 and math.isfinite(map_resolution)):
            raise ValueError(f'map resolution must be a positive number, got {map_resolution}')
        factor = max(int(round(resolution / map_resolution)), 1)
        self.resolution = factor * map_resolution
        self.origin = (float(origin[0]), float(origin[1]))
        occupied = cells.T >= OCCUPIED_AT                       # [column i, row j]
        pad = (-np.array(occupied.shape)) % factor
        occupied = np.pad(occupied, ((0, pad[0]), (0, pad[1])), constant_values=True)
        occupied = occupied.reshape(occupied.shape[0] // factor, factor,
                                    occupied.shape[1] // factor, factor).any(axis=(1, 3))
        self.shape = occupied.shape
        need = radius + margin
        # clearance from cell centre to the nearest occupied cell's edge (half a cell nearer
        # than its centre), capped where it no longer matters
        reach = max(preferred_clearance, need) + self.resolution
        self.clearance = grid_clearance(occupied, self.resolution, reach) - self.resolution / 2
        self.base_free = self.clearance >= need
        shortfall = np.clip((preferred_clearance - self.clearance) / preferred_clearance, 0, 1)
        self.cell_cost = 1.0 + clearance_weight * shortfall
        self.field = None
        self.goal = None

    def cell(self, xy) -> tuple[int, int] | None:
        """The cell containing xy, None outside the grid."""
        i = math.floor((xy[0] - self.origin[0]) / self.resolution)
        j = math.floor((xy[1] - self.origin[1]) / self.resolution)
        if 0 <= i < self.shape[0] and 0 <= j < self.shape[1]:
            return i, j
        return None

    def centre(self, cell) -> tuple[float, float]:
        return (self.origin[0] + (cell[0] + 0.5) * self.resolution,
                self.origin[1] + (cell[1] + 0.5) * self.resolution)

    def set_goal(self, goal) -> str | None:
        """Compute the cost field to goal; returns None, or why no plan can reach it."""
        self.goal, self.field = (float(goal[0]), float(goal[1])), None
        cell = self.cell(self.goal)
        if cell is None:
            return f'goal ({goal[0]:.2f}, {goal[1]:.2f}) is outside the map'
        if self.clearance[cell] <= 0:
            return f'goal ({goal[0]:.2f}, {goal[1]:.2f}) is inside an obstacle'
        free = self.base_free.copy()
        free[cell] = True                  # the goal counts even if it grazes the margin
        self.field = cost_field(free, self.cell_cost, cell, self.resolution)
        return None

    def path_distance(self, xy, reach: int = 3) -> float:
        """The length of the field's path to the goal from the point xy itself (not its
        cell's centre): the least, over the free cells within `reach` cells, of a cell's
        cost plus the straight distance to its centre, m. It moves smoothly as xy does, so
        that its change over a control step (a few cm) measures progress along the path;
        inf without a goal, off the map or with no free cell that near."""
        here = self.cell(xy) if self.field is not None else None
        if here is None:
            return math.inf
        i0, j0 = here
        i1, i2 = max(i0 - reach, 0), min(i0 + reach + 1, self.shape[0])
        j1, j2 = max(j0 - reach, 0), min(j0 + reach + 1, self.shape[1])
        cx = self.origin[0] + (np.arange(i1, i2) + 0.5) * self.resolution - float(xy[0])
        cy = self.origin[1] + (np.arange(j1, j2) + 0.5) * self.resolution - float(xy[1])
        return float(np.min(self.field[i1:i2, j1:j2] + np.hypot(cx[:, None], cy[None, :])))

    def plan(self, start) -> np.ndarray:
        """(n, 2) cell centres from start to the goal, ending at the goal itself; empty when
        there is no goal, start is off the map or no free path joins them."""
        here = self.cell(start) if self.field is not None else None
        if here is None:
            return np.zeros((0, 2))
        cells = descend(self.field, here, self.field.size, self.resolution)
        if not cells or self.field[cells[-1]] != 0.0:
            return np.zeros((0, 2))
        points = np.array([self.centre(c) for c in cells])
        points[-1] = self.goal
        return points


# the footprint the progress 'path' field keeps clear (the trained robot's 0.18 m; with the
# planner's 6 cm margin), and no clearance pricing: the shortest path's length
PATH_RADIUS = 0.18


def path_field(cells, origin, map_resolution: float, goal) -> GridPlanner | None:
    """A GridPlanner of the shortest paths to goal on the grid (for progress 'path'), or
    None when no path can reach the goal (outside the map, inside an obstacle)."""
    planner = GridPlanner(cells, origin, map_resolution, PATH_RADIUS, clearance_weight=0.0)
    return None if planner.set_goal(goal) else planner


def lookahead_point(points: np.ndarray, xy, lookahead: float) -> tuple[tuple, float]:
    """(the point `lookahead` m along the path beyond its point nearest to xy, or its end;
    the distance from xy to that nearest point)."""
    point, off, _ = _along(points, xy, lookahead)
    return point, off


def steering_point(points: np.ndarray, xy, lookahead: float) -> tuple[tuple, float]:
    """(what the policy is shown as its goal: the bearing of the lookahead point, at the
    length of path left from the point nearest to xy; the distance from xy to that point).
    The policy meets a way round as it meets a far goal: shown the lookahead point itself
    (1.5 m off, past a corner) it drives at it as at a goal in the open, into the corner
    (docs/EXPERIMENTS.md)."""
    point, off, left = _along(points, xy, lookahead)
    seen = math.hypot(point[0] - xy[0], point[1] - xy[1])
    if seen < 1e-6 or left <= seen:
        return point, off
    scale = left / seen
    return (float(xy[0] + (point[0] - xy[0]) * scale),
            float(xy[1] + (point[1] - xy[1]) * scale)), off


def _along(points: np.ndarray, xy, lookahead: float) -> tuple[tuple, float, float]:
    """lookahead_point's two, and the path's length from the point nearest to xy."""
    d = np.hypot(points[:, 0] - xy[0], points[:, 1] - xy[1])
    k = int(np.argmin(d))
    ahead = np.cumsum(np.hypot(*np.diff(points[k:], axis=0).T)) if k + 1 < len(points) \
        else np.zeros(0)
    beyond = int(np.searchsorted(ahead, lookahead))
    j = min(k + beyond + 1, len(points) - 1) if len(ahead) else k
    left = float(ahead[-1]) if len(ahead) else 0.0
    return (float(points[j, 0]), float(points[j, 1])), float(d[k]), left


@dataclass
class PlanFollower:
    """The subgoal along the last plan received (steering_point), while that plan is
    usable: made since the episode began (a plan of the previous episode's pose, or of its
    map, is not), no older than timeout_ns (step time; 0: any age), ending at the current
    goal, and the robot within MAX_DEVIATION of it. lookahead 0: plans are ignored."""
    lookahead: float
    timeout_ns: int
    points: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    stamp_ns: int = -1

    def take(self, points, stamp_ns: int):
        self.points = np.asarray(points, float).reshape(-1, 2)
        self.stamp_ns = int(stamp_ns)

    def clear(self):
        self.points, self.stamp_ns = np.zeros((0, 2)), -1

    def fresh(self, now_ns: int, since_ns: int = 0) -> bool:
        """The last plan (an empty one too: the planner's answer that it has none) was
        made since since_ns and is no older than timeout_ns at now_ns."""
        return self.stamp_ns >= since_ns and (self.timeout_ns <= 0
                                              or now_ns - self.stamp_ns <= self.timeout_ns)

    def usable(self, goal, now_ns: int, since_ns: int = 0) -> bool:
        return (self.lookahead > 0 and len(self.points) > 0 and self.fresh(now_ns, since_ns)
                and goal is not None and math.hypot(self.points[-1, 0] - goal[0],
                                                    self.points[-1, 1] - goal[1]) <= END_TOLERANCE)

    def subgoal(self, pose, goal, now_ns: int, since_ns: int = 0) -> tuple | None:
        if not self.usable(goal, now_ns, since_ns):
            return None
        point, off = steering_point(self.points, pose, self.lookahead)
        return point if off <= MAX_DEVIATION else None
