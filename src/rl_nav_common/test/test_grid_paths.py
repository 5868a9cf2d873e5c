"""grid_paths: the cost field is the exact shortest path cost of the 8-connected grid, its
descent is a path to the goal, and clearances are the nearest occupied cell's distance."""

import math

import numpy as np

from rl_nav_common.grid_paths import cost_field, descend, grid_clearance


def test_the_field_is_the_octile_distance_in_an_open_grid():
    free = np.ones((12, 9), bool)
    field = cost_field(free, np.ones(free.shape), (2, 3), 0.5)
    for cell in [(2, 3), (11, 3), (2, 8), (10, 0), (0, 0)]:
        di, dj = abs(cell[0] - 2), abs(cell[1] - 3)
        octile = (max(di, dj) - min(di, dj) + math.sqrt(2) * min(di, dj)) * 0.5
        assert math.isclose(field[cell], octile), (cell, field[cell], octile)


def test_the_path_goes_round_a_wall_and_stops_where_there_is_none():
    free = np.ones((10, 10), bool)
    free[5, :8] = False                       # a wall with a gap at the top
    field = cost_field(free, np.ones(free.shape), (8, 1), 0.1)
    path = descend(field, (1, 1), 100, 0.1)
    assert path[0] == (1, 1) and path[-1] == (8, 1)
    assert all(free[c] for c in path) and any(c[1] >= 8 for c in path)    # through the gap
    steps = [max(abs(a[0] - b[0]), abs(a[1] - b[1])) for a, b in zip(path, path[1:])]
    assert steps and max(steps) == 1                     # neighbour to neighbour
    free[5, :] = False                        # closed: no path, an infinite cost
    field = cost_field(free, np.ones(free.shape), (8, 1), 0.1)
    assert math.isinf(field[1, 1]) and descend(field, (1, 1), 100, 0.1) == []


def test_costly_cells_are_avoided_where_a_detour_is_cheaper():
    free = np.ones((9, 9), bool)
    cost = np.ones(free.shape)
    cost[4, 1:8] = 50.0                        # a strip that is free but dear
    field = cost_field(free, cost, (8, 4), 0.1)
    path = descend(field, (0, 4), 100, 0.1)
    assert path[-1] == (8, 4) and all(cost[c] == 1.0 for c in path)


def test_clearance_is_the_nearest_occupied_cell_within_reach():
    rng = np.random.default_rng(0)
    occupied = rng.random((30, 25)) < 0.03
    out = grid_clearance(occupied, 0.1, 0.8)
    cells = np.argwhere(occupied)
    for i, j in [(0, 0), (15, 12), (29, 24), (7, 20)]:
        exact = np.min(np.hypot(cells[:, 0] - i, cells[:, 1] - j)) * 0.1
        assert math.isclose(out[i, j], min(exact, 0.8), abs_tol=1e-9), (i, j)
    assert (out[occupied] == 0).all() and out.max() <= 0.8
