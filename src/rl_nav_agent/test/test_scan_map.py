"""core/scan_map.py: the grid a robot builds from its own scans marks what it saw (returns
seen in more than one scan occupied, the beams' way free, the rest unknown), forgets what moved
away, takes nothing passing for an obstacle, ignores readings that are none, and a plan on
it goes round a dead end only once the dead end was seen."""

import math

import numpy as np
import pytest

from rl_nav_agent.core.plan import GridPlanner
from rl_nav_agent.core.scan_map import HIT, MAX_BEAMS, OCCUPIED, ScanMap

N = 360
ANGLE_MIN, INC = -math.pi, 2 * math.pi / N
RANGE_MAX = 3.5
SEEN = math.ceil(OCCUPIED / HIT - 1e-9)     # scans of a return that make it an obstacle


def see(grid, ranges, pose, times: int = SEEN):
    """The robot standing at pose, taking the same scan `times` times."""
    for _ in range(times):
        grid.add(ranges, ANGLE_MIN, INC, RANGE_MAX, pose)


def wall_scan(pose, x_wall: float) -> np.ndarray:
    """Ranges from pose to a wall along x = x_wall (+inf where it is out of range)."""
    a = pose[2] + ANGLE_MIN + INC * np.arange(N)
    with np.errstate(divide='ignore'):
        r = np.where(np.cos(a) > 1e-9, (x_wall - pose[0]) / np.cos(a), np.inf)
    return np.where(r < RANGE_MAX, r, np.inf)


def cell(grid, x, y):
    c = grid.cells()
    return c[int((y - grid.origin[1]) / grid.resolution),
             int((x - grid.origin[0]) / grid.resolution)]


def test_returns_are_occupied_the_beams_way_free_and_the_rest_unknown():
    grid = ScanMap.around((0.0, 0.0), (5.0, 0.0))
    assert grid.origin == pytest.approx((-4.0, -4.0))
    assert grid.cells().shape == (80, 130) and (grid.cells() == -1).all()
    see(grid, wall_scan((0.0, 0.0, 0.0), 2.05), (0.0, 0.0, 0.0), SEEN - 1)
    assert cell(grid, 2.05, 0.0) == -1 and cell(grid, 1.0, 0.0) == 0    # not yet: a passer?
    see(grid, wall_scan((0.0, 0.0, 0.0), 2.05), (0.0, 0.0, 0.0), 1)
    assert cell(grid, 2.05, 0.0) == 100 and cell(grid, 2.05, 1.0) == 100
    assert cell(grid, 1.0, 0.0) == 0 and cell(grid, -2.0, 0.5) == 0     # seen free
    assert cell(grid, 3.0, 0.0) == -1                                    # behind the wall
    assert cell(grid, 0.0, 3.8) == -1                                    # out of range
    # the same wall seen from a turned pose lands in the same cells (odometry frame)
    turned = ScanMap.around((0.0, 0.0), (5.0, 0.0))
    pose = (0.5, 0.2, 0.7)
    see(turned, wall_scan(pose, 2.05), pose)
    assert cell(turned, 2.05, 0.0) == 100 and cell(turned, 1.0, 0.0) == 0


def test_a_moving_obstacle_is_forgotten_once_beams_pass_where_it_was():
    grid = ScanMap.around((0.0, 0.0), (3.0, 0.0))
    r = np.full(N, np.inf)
    ahead = N // 2                                   # the beam at angle 0
    r[ahead - 2:ahead + 3] = 1.5                     # a small disc 1.5 m ahead
    see(grid, r, (0.0, 0.0, 0.0))                    # standing there
    assert cell(grid, 1.5, 0.0) == 100
    gone = np.full(N, np.inf)
    for _ in range(4):                               # it moved away: the beams go on
        grid.add(gone, ANGLE_MIN, INC, RANGE_MAX, (0.0, 0.0, 0.0))
    assert cell(grid, 1.5, 0.0) == 0


def test_an_obstacle_passing_through_leaves_no_trace():
    """A disc 0.2 m wide crossing the robot's view 1.5 m ahead, a cell (0.1 m) of its way
    in each scan (1 m/s): no cell it passed is an obstacle."""
    grid = ScanMap.around((0.0, 0.0), (3.0, 0.0))
    for k in range(-6, 7):
        y = 0.1 * k
        a = ANGLE_MIN + INC * np.arange(N)
        r = np.full(N, np.inf)
        near = np.abs(1.5 * np.tan(a) - y) < 0.1
        r[near & (np.cos(a) > 0.9)] = 1.5
        grid.add(r, ANGLE_MIN, INC, RANGE_MAX, (0.0, 0.0, 0.0))
    assert not (grid.cells() == 100).any()


def test_a_wall_the_robot_drives_along_stays_an_obstacle():
    """A wall's face along y = 0.45 (inside a row of cells) beside a robot driving along
    y = 0, as in a maze's corridor: the beams that reach far along it cross its cells at a
    grazing angle just short of their own returns; the wall stays occupied wherever it was
    seen, with no gap a plan could run through (half its cells were lost before)."""
    grid = ScanMap.around((0.0, 0.0), (6.0, 0.0))
    for x in np.arange(0.0, 6.0, 0.05):                # 0.5 m/s, a scan every 0.1 s
        a = ANGLE_MIN + INC * np.arange(N)
        with np.errstate(divide='ignore'):
            r = np.where(np.sin(a) > 1e-9, 0.45 / np.sin(a), np.inf)
        grid.add(np.where(r < RANGE_MAX, r, np.inf), ANGLE_MIN, INC, RANGE_MAX, (x, 0.0, 0.0))
    c = grid.cells()
    row = int((0.45 - grid.origin[1]) / grid.resolution)
    columns = [int((x - grid.origin[0]) / grid.resolution) for x in np.arange(0.0, 6.0, 0.1)]
    wall = c[row, columns] == 100
    assert wall.all(), f'the wall lost {int((~wall).sum())} of its {len(wall)} cells'
    assert cell(grid, 3.0, 0.0) == 0 and cell(grid, 3.0, 0.3) == 0   # the corridor free


def test_readings_that_are_none_add_nothing_and_dense_scans_are_thinned():
    grid = ScanMap.around((0.0, 0.0), (3.0, 0.0))
    grid.add(np.full(N, np.nan), ANGLE_MIN, INC, RANGE_MAX, (0.0, 0.0, 0.0))
    grid.add(np.full(N, -np.inf), ANGLE_MIN, INC, RANGE_MAX, (0.0, 0.0, 0.0))
    assert (grid.cells() == -1).all()
    n = 10 * MAX_BEAMS                               # a dense lidar: the same wall
    dense = ScanMap.around((0.0, 0.0), (3.0, 0.0))
    a = ANGLE_MIN + (2 * math.pi / n) * np.arange(n)
    with np.errstate(divide='ignore'):
        r = np.where(np.cos(a) > 1e-9, 2.05 / np.cos(a), np.inf)
    for _ in range(SEEN):
        dense.add(np.where(r < RANGE_MAX, r, np.inf), ANGLE_MIN, 2 * math.pi / n, RANGE_MAX,
                  (0.0, 0.0, 0.0))
    assert cell(dense, 2.05, 0.0) == 100 and cell(dense, 1.0, 0.5) == 0
    with pytest.raises(ValueError, match='resolution'):
        ScanMap((0, 0), (1, 1), resolution=0.0)


def test_a_plan_on_the_scan_map_goes_round_a_dead_end_once_it_was_seen():
    """A wall across the way (y from -1 to 1 at x = 2): unseen, the plan runs straight
    through; seen, round its end."""
    start, goal = (0.0, 0.0), (4.0, 0.0)
    grid = ScanMap.around(start, goal)

    def plan():
        planner = GridPlanner(grid.cells(), grid.origin, grid.resolution, 0.18)
        assert planner.set_goal(goal) is None
        return planner.plan(start)

    straight = plan()
    assert np.abs(straight[:, 1]).max() < 0.2
    a = ANGLE_MIN + INC * np.arange(N)
    with np.errstate(divide='ignore', invalid='ignore'):
        r = np.where(np.cos(a) > 1e-9, 2.0 / np.cos(a), np.inf)
        r = np.where(np.abs(r * np.sin(a)) <= 1.0, r, np.inf)
    see(grid, r, (0.0, 0.0, 0.0))
    around = plan()
    assert np.abs(around[:, 1]).max() > 1.0                 # past the wall's end

    def length(points):
        return np.hypot(*np.diff(points, axis=0).T).sum()
    assert length(around) > length(straight) + 0.5


def test_the_box_grows_with_a_robot_near_its_edge_and_keeps_what_it_saw():
    grid = ScanMap.around((0.0, 0.0), (1.0, 0.0), margin=2.0)
    see(grid, wall_scan((0.0, 0.0, 0.0), 1.55), (0.0, 0.0, 0.0))
    before = grid.cells().copy()
    assert grid.holds((0.0, 0.0), 1.0) and not grid.holds((-1.5, 0.0), 1.0)
    assert not grid.cover((0.0, 0.0))                        # well inside: unchanged
    assert grid.cover((-1.5, -1.8))                          # near two edges: grown
    assert grid.holds((-1.5, -1.8), 1.0) and grid.cells().shape[0] > before.shape[0]
    assert cell(grid, 1.55, 0.0) == 100 and cell(grid, 0.5, 0.0) == 0   # kept where it was
    assert (grid.cells() != -1).sum() == (before != -1).sum()


def test_a_way_that_leads_out_of_the_box_is_found_by_growing_it():
    """A wall at x = 1.5 seen across the whole box (|y| <= 2) between the robot and the goal:
    no way inside the box, but its ends lie outside it, unseen. The plan grows the box and
    goes round; the wall it saw is kept."""
    start, goal = (0.0, 0.0), (3.0, 0.0)
    grid = ScanMap.around(start, goal, margin=2.0)
    see(grid, wall_scan((0.0, 0.0, 0.0), 1.5), (0.0, 0.0, 0.0))
    assert cell(grid, 1.55, 1.9) == 100 and cell(grid, 1.55, -1.9) == 100
    rows = grid.rows
    points, problem = grid.plan(goal, start, 0.18)
    assert problem is None and len(points) and np.abs(points[:, 1]).max() > 2.0
    assert grid.rows > rows and cell(grid, 1.55, 0.0) == 100
    assert tuple(points[-1]) == goal


def test_a_robot_walled_in_grows_the_box_a_bounded_number_of_times():
    grid = ScanMap.around((0.0, 0.0), (3.0, 0.0), margin=2.0)
    see(grid, np.full(N, 1.0), (0.0, 0.0, 0.0))               # a ring about the robot
    shape = grid.cells().shape
    points, problem = grid.plan((3.0, 0.0), (0.0, 0.0), 0.18)
    assert problem is None and len(points) == 0
    grown = grid.cells().shape
    assert grown[0] > shape[0] and grown[1] > shape[1]
    assert len(grid.plan((3.0, 0.0), (0.0, 0.0), 0.18)[0]) == 0
    assert grid.cells().shape == grown                         # not again
