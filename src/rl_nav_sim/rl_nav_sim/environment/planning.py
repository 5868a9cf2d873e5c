"""Shortest collision-free paths for a disc robot on a world's static map.

`CostToGo(world, goal, radius)` rasterises the room (cells of `resolution` m), marks a cell
free when its centre has at least `radius + margin` of clearance to every static obstacle,
and computes every free cell's cost to the goal over the 8-connected grid. A step costs its
length times a penalty that grows as clearance falls below `preferred_clearance`, so paths
keep away from obstacles where the room allows. The field is exact for that graph: it is
relaxed (vectorised Bellman-Ford over the eight neighbour shifts) until nothing changes.

Uses: checking that an episode is solvable (`reachable`), and the map-aware expert that
makes demonstrations (rl_nav_tools/expert.py). The learned policies never see the map.
"""

from __future__ import annotations

import math

import numpy as np

from rl_nav_sim.environment.sampling import clearance
from rl_nav_sim.environment.world import World

NEIGHBOURS = [(-1, -1), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1)]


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
        self.field = self._relax(goal_cell)

    def cell(self, xy) -> tuple[int, int]:
        i = int(np.clip(math.floor(xy[0] / self.resolution), 0, self.shape[0] - 1))
        j = int(np.clip(math.floor(xy[1] / self.resolution), 0, self.shape[1] - 1))
        return i, j

    def centre(self, cell) -> tuple[float, float]:
        return ((cell[0] + 0.5) * self.resolution, (cell[1] + 0.5) * self.resolution)

    def _relax(self, goal_cell) -> np.ndarray:
        field = np.full(self.shape, np.inf)
        field[goal_cell] = 0.0
        blocked = ~self.free
        padded = np.full((self.shape[0] + 2, self.shape[1] + 2), np.inf)
        cost = np.pad(self.cell_cost, 1, constant_values=np.inf)
        inner = (slice(1, -1), slice(1, -1))
        while True:
            padded[inner] = field
            best = field.copy()
            for di, dj in NEIGHBOURS:
                src = (slice(1 + di, padded.shape[0] - 1 + di),
                       slice(1 + dj, padded.shape[1] - 1 + dj))
                step = math.hypot(di, dj) * 0.5 * (cost[inner] + cost[src]) * self.resolution
                np.minimum(best, padded[src] + step, out=best)
            best[blocked] = np.inf
            best[goal_cell] = 0.0
            if np.array_equal(best, field):
                return field
            field = best

    def cost(self, xy) -> float:
        """Cost to go from the cell containing xy (inf where no free path exists), m."""
        return float(self.field[self.cell(xy)])

    def potential(self, xy, reach: int = 3) -> float:
        """A continuous cost to go from the point xy (not its cell): the least, over the
        free cells within `reach` cells, of a cell's cost plus the straight distance from xy
        to its centre, m. Where the cell cost jumps by a cell's length, this moves smoothly,
        so that its differences over a control step (a few cm) measure progress along the
        path; inf where no free cell is that close."""
        i0, j0 = self.cell(xy)
        i1, i2 = max(i0 - reach, 0), min(i0 + reach + 1, self.shape[0])
        j1, j2 = max(j0 - reach, 0), min(j0 + reach + 1, self.shape[1])
        window = self.field[i1:i2, j1:j2]
        cx = (np.arange(i1, i2) + 0.5) * self.resolution - float(xy[0])
        cy = (np.arange(j1, j2) + 0.5) * self.resolution - float(xy[1])
        return float(np.min(window + np.hypot(cx[:, None], cy[None, :])))

    def reachable(self, xy) -> bool:
        return math.isfinite(self.cost(xy))

    def descend(self, xy, cells: int) -> list[tuple[float, float]]:
        """Up to `cells` cell centres along the steepest descent of the field from xy (the
        shortest path from there), ending at the goal cell if it is reached first. From a
        cell without a path (inside the margin), it starts at the best free neighbour
        within 3 cells."""
        here = self.cell(xy)
        if not math.isfinite(self.field[here]):
            here = self._nearest_finite(here, 3)
            if here is None:
                return []
        path = [self.centre(here)]
        for _ in range(cells):
            if self.field[here] == 0.0:
                break
            i, j = here
            options = [(i + di, j + dj) for di, dj in NEIGHBOURS
                       if 0 <= i + di < self.shape[0] and 0 <= j + dj < self.shape[1]]
            nxt = min(options, key=lambda c: self.field[c])
            if not self.field[nxt] < self.field[here]:
                break
            here = nxt
            path.append(self.centre(here))
        return path

    def _nearest_finite(self, cell, reach: int):
        i0, j0 = cell
        best, best_key = None, math.inf
        for i in range(max(i0 - reach, 0), min(i0 + reach + 1, self.shape[0])):
            for j in range(max(j0 - reach, 0), min(j0 + reach + 1, self.shape[1])):
                key = math.hypot(i - i0, j - j0) * self.resolution * 10 + self.field[i, j]
                if math.isfinite(self.field[i, j]) and key < best_key:
                    best, best_key = (i, j), key
        return best
