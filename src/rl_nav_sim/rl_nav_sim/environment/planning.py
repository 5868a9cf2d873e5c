"""Shortest collision-free paths for a disc robot on a world's static map.

`CostToGo(world, goal, radius)` rasterises the room (cells of `resolution` m), marks a cell
free when its centre has at least `radius + margin` of clearance to every static obstacle,
and computes every free cell's cost to the goal over the 8-connected grid
(rl_nav_common/grid_paths.py). A step costs its length times a penalty that grows as
clearance falls below `preferred_clearance`, so paths keep away from obstacles where the
room allows.

Uses: checking that an episode is solvable (`reachable`), and the map-aware expert that
makes demonstrations (rl_nav_tools/learning/expert.py). The learned policies never see the map.
"""

from __future__ import annotations

import math

import numpy as np

from rl_nav_common.grid_paths import cost_field, descend
from rl_nav_sim.environment.sampling import clearance
from rl_nav_sim.environment.world import World


class CostToGo:
    def __init__(self, world: World, goal, radius: float, resolution: float = 0.1,
                 margin: float = 0.06, preferred_clearance: float = 0.45,
                 clearance_weight: float = 3.0):
        if not resolution > 0:
            raise ValueError(f'resolution must be > 0, got {resolution}')
        self.world, self.resolution = world, resolution
        self.goal = (float(goal[0]), float(goal[1]))
        sx, sy = world.size
        self.shape = (max(int(math.ceil(sx / resolution)), 1),
                      max(int(math.ceil(sy / resolution)), 1))
        ix, iy = np.meshgrid(np.arange(self.shape[0]), np.arange(self.shape[1]), indexing='ij')
        centres = np.stack([(ix.ravel() + 0.5) * resolution, (iy.ravel() + 0.5) * resolution], 1)
        self.clearance = clearance(world, centres).reshape(self.shape)
        self.free = self.clearance >= radius + margin
        shortfall = np.clip((preferred_clearance - self.clearance) / preferred_clearance, 0, 1)
        self.cell_cost = 1.0 + clearance_weight * shortfall
        goal_cell = self.cell(self.goal)
        self.free[goal_cell] = True          # the goal counts even if it grazes the margin
        self.field = cost_field(self.free, self.cell_cost, goal_cell, resolution)

    def cell(self, xy) -> tuple[int, int]:
        i = int(np.clip(math.floor(xy[0] / self.resolution), 0, self.shape[0] - 1))
        j = int(np.clip(math.floor(xy[1] / self.resolution), 0, self.shape[1] - 1))
        return i, j

    def centre(self, cell) -> tuple[float, float]:
        return ((cell[0] + 0.5) * self.resolution, (cell[1] + 0.5) * self.resolution)

    def cost(self, xy) -> float:
        """Cost to go from the cell containing xy (inf where no free path exists), m."""
        return float(self.field[self.cell(xy)])

    def reachable(self, xy) -> bool:
        return math.isfinite(self.cost(xy))

    def descend(self, xy, cells: int) -> list[tuple[float, float]]:
        """Up to `cells` cell centres along the steepest descent of the field from xy (the
        shortest path from there), ending at the goal cell if it is reached first. From a
        cell without a path (inside the margin), it starts at the best free neighbour
        within 3 cells."""
        return [self.centre(c) for c in
                descend(self.field, self.cell(xy), cells, self.resolution)]
