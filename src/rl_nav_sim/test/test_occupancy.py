"""environment/occupancy.py: the room as an occupancy grid, cell by cell."""

import numpy as np
import pytest

from rl_nav_sim.environment.occupancy import OCCUPIED, occupancy_grid
from rl_nav_sim.environment.sampling import clearance
from rl_nav_sim.environment.world import Box, Circle, World, resolve_world


def test_cells_follow_obstacles_and_walls():
    world = World('t', (2.0, 1.0), [Box((0.5, 0.5), (0.2, 0.2)), Circle((1.5, 0.5), 0.1)])
    cells, origin = occupancy_grid(world, resolution=0.05, margin=0.1)
    assert origin == (-0.1, -0.1) and cells.shape == (24, 44) and cells.dtype == np.int8

    def at(x, y):
        return cells[int((y - origin[1]) / 0.05), int((x - origin[0]) / 0.05)]
    assert at(0.5, 0.5) == OCCUPIED and at(1.5, 0.5) == OCCUPIED      # box, circle
    assert at(1.0, 0.5) == 0 and at(0.5, 0.75) == 0                    # free floor
    assert at(-0.05, 0.5) == OCCUPIED and at(2.05, 0.95) == OCCUPIED   # beyond the walls
    assert at(1.5, 0.65) == 0                                          # just off the circle


def test_open_world_has_no_walls_and_bad_resolution_is_refused():
    open_world = World('o', (1.0, 1.0), [], enclosed=False)
    cells, _ = occupancy_grid(open_world, 0.1)
    assert (cells == 0).all()
    with pytest.raises(ValueError, match='resolution'):
        occupancy_grid(open_world, 0.0)


def test_builtin_world_agrees_with_the_clearance_the_simulator_samples_with():
    world = resolve_world('random_obstacles', seed=3)
    cells, origin = occupancy_grid(world, 0.05)
    rows, columns = cells.shape
    jj, ii = np.meshgrid(np.arange(rows), np.arange(columns), indexing='ij')
    centres = np.stack([origin[0] + (ii.ravel() + 0.5) * 0.05,
                        origin[1] + (jj.ravel() + 0.5) * 0.05], 1)
    room = clearance(world, centres).reshape(rows, columns)
    assert (cells[room > 0.05] == 0).all()      # a cell or more off obstacles: free
    assert (cells[room == 0] == OCCUPIED).mean() > 0.99  # inside (edges may round either way)
    assert 0.05 < (cells == OCCUPIED).mean() < 0.5
