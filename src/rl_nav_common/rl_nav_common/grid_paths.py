"""Shortest paths on a grid of cells, in NumPy: the cost to go of every cell to a goal cell
over the 8-connected grid, the steepest descent of that field (the path), and each cell's
clearance to the nearest occupied cell of an occupancy grid.

    field = cost_field(free, cell_cost, goal_cell, resolution)   # inf where no path
    cells = descend(field, start_cell, max_cells, resolution)    # start ... goal
    metres = grid_clearance(occupied, resolution, reach)         # capped at reach

Used by the simulators' expert (rl_nav_sim/environment/planning.py, from a world's
geometry) and by the agent's planner (rl_nav_agent/core/plan.py, from a map message).
"""

from __future__ import annotations

import math

import numpy as np

NEIGHBOURS = [(-1, -1), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1)]


def cost_field(free: np.ndarray, cell_cost: np.ndarray, goal_cell, resolution: float):
    """Every cell's cost to the goal cell, m (inf for blocked cells and cells without a
    path). A step between neighbours costs its length times the mean of their cell_cost.
    Exact for that graph: relaxed (Bellman-Ford over the eight neighbour shifts, vectorised)
    until nothing changes. The goal cell counts as free."""
    shape = free.shape
    field = np.full(shape, np.inf)
    field[goal_cell] = 0.0
    blocked = ~free
    padded = np.full((shape[0] + 2, shape[1] + 2), np.inf)
    cost = np.pad(cell_cost, 1, constant_values=np.inf)
    inner = (slice(1, -1), slice(1, -1))
    steps = []
    for di, dj in NEIGHBOURS:
        src = (slice(1 + di, padded.shape[0] - 1 + di), slice(1 + dj, padded.shape[1] - 1 + dj))
        steps.append((src, math.hypot(di, dj) * 0.5 * (cost[inner] + cost[src]) * resolution))
    while True:
        padded[inner] = field
        best = field.copy()
        for src, step in steps:
            np.minimum(best, padded[src] + step, out=best)
        best[blocked] = np.inf
        best[goal_cell] = 0.0
        if np.array_equal(best, field):
            return field
        field = best


def nearest_finite(field: np.ndarray, cell, reach: int, resolution: float):
    """The cell within `reach` cells of `cell` with a finite cost that is best by ten times
    its distance plus its cost (both m); None if there is none."""
    i0, j0 = cell
    best, best_key = None, math.inf
    for i in range(max(i0 - reach, 0), min(i0 + reach + 1, field.shape[0])):
        for j in range(max(j0 - reach, 0), min(j0 + reach + 1, field.shape[1])):
            key = math.hypot(i - i0, j - j0) * resolution * 10 + field[i, j]
            if math.isfinite(field[i, j]) and key < best_key:
                best, best_key = (i, j), key
    return best


def descend(field: np.ndarray, cell, max_cells: int, resolution: float,
            reach: int = 3) -> list[tuple[int, int]]:
    """Up to max_cells + 1 cells along the steepest descent of the field from `cell` (the
    shortest path from there), ending at the goal (cost 0) if it is reached first. From a
    cell without a path (inside an obstacle's margin) it starts at the best cell with one
    within `reach` cells (nearest_finite); [] if there is none."""
    here = tuple(cell)
    if not math.isfinite(field[here]):
        here = nearest_finite(field, here, reach, resolution)
        if here is None:
            return []
    path = [here]
    for _ in range(max_cells):
        if field[here] == 0.0:
            break
        i, j = here
        options = [(i + di, j + dj) for di, dj in NEIGHBOURS
                   if 0 <= i + di < field.shape[0] and 0 <= j + dj < field.shape[1]]
        nxt = min(options, key=lambda c: field[c])
        if not field[nxt] < field[here]:
            break
        here = nxt
        path.append(here)
    return path


def grid_clearance(occupied: np.ndarray, resolution: float, reach: float) -> np.ndarray:
    """Distance from each cell's centre to the nearest occupied cell's centre, m, capped at
    `reach` (cells farther than reach from every occupied cell get reach; occupied cells 0).
    Exact within reach: the minimum over every offset of the disc of that radius."""
    r = int(math.ceil(reach / resolution))
    rows, cols = occupied.shape
    out = np.full(occupied.shape, float(reach))
    padded = np.zeros((rows + 2 * r, cols + 2 * r), bool)
    padded[r:r + rows, r:r + cols] = occupied
    for di in range(-r, r + 1):
        for dj in range(-r, r + 1):
            d = math.hypot(di, dj) * resolution
            if d >= reach:
                continue
            shifted = padded[r + di:r + di + rows, r + dj:r + dj + cols]
            np.minimum(out, np.where(shifted, d, reach), out=out)
    return out
