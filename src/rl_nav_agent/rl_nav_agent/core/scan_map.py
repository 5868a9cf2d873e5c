"""An occupancy grid the robot builds from its own scans and odometry, for planning where no
map is given (issue #30: a mapless policy in a maze does not remember the dead ends it has
seen). Unknown cells count as free, as a planner that explores optimistically treats them:
a plan on this grid runs through what the robot has not seen yet and around what it has.

    grid = ScanMap.around(start, goal)          # a box about both, in the odometry frame
    grid.add(ranges, angle_min, angle_increment, range_max, pose)    # each scan
    cells = grid.cells()      # nav_msgs/OccupancyGrid's layout: 100, 0 (seen free), -1

Each scan adds HIT to the cell of every return and takes MISS off every other cell its
beams crossed, but for those next to a return (a beam grazing a wall crosses the wall's
cells short of its own return: a maze's wall along the robot's way was wiped out and
planned through), the score held to [LOW, HIGH]; a cell is occupied from OCCUPIED on, so a
return must come back in a second scan: a wall in view is an obstacle from its second scan
on, a mover that passes a cell within a scan leaves none there (among crowds, plans on a
grid that took a single return for an obstacle led the robot round the discs' traces:
docs/EXPERIMENTS.md), and a moving obstacle's old cells are cleared by the beams that later
pass them.
Pure NumPy; plan() plans on cells() with core/plan.py's GridPlanner.
"""

from __future__ import annotations

import math

import numpy as np

from rl_nav_agent.core.plan import GridPlanner

HIT, MISS = 0.3, 0.4
LOW, HIGH, OCCUPIED = -2.0, 3.0, 0.5
MAX_BEAMS = 2048           # beams drawn of a scan (a denser one is thinned evenly)
MAX_REACH = 8.0            # m of each beam drawn (a longer-range lidar's far returns are not)
MARGIN = 4.0               # m about the start and goal: the box a plan may use
GROWTHS = 2                # times a box that holds no way to the goal is grown by MARGIN


class ScanMap:
    def __init__(self, origin, size, resolution: float = 0.1):
        if not (resolution > 0 and math.isfinite(resolution)):
            raise ValueError(f'scan map resolution must be a positive number, got {resolution}')
        self.origin = (float(origin[0]), float(origin[1]))
        self.resolution = float(resolution)
        self.cols = max(int(math.ceil(size[0] / resolution)), 1)
        self.rows = max(int(math.ceil(size[1] / resolution)), 1)
        self.score = np.zeros(self.rows * self.cols)
        self.growths_left = GROWTHS       # plan() may grow the box this many times more
        self._steps = None

    @classmethod
    def around(cls, *points, margin: float = MARGIN, resolution: float = 0.1) -> ScanMap:
        xy = np.asarray([p[:2] for p in points], float)
        low, high = xy.min(axis=0) - margin, xy.max(axis=0) + margin
        return cls(low, high - low, resolution)

    def holds(self, xy, inset: float = 0.0) -> bool:
        """Whether xy lies in the box, at least inset m inside its edges."""
        return (self.origin[0] + inset <= xy[0] <= self.origin[0] + self.cols
                * self.resolution - inset and self.origin[1] + inset <= xy[1]
                <= self.origin[1] + self.rows * self.resolution - inset)

    def cover(self, xy, inset: float = 1.0, margin: float = MARGIN) -> bool:
        """Grow the box, keeping what was seen, when xy is nearer than inset to its edge (a
        robot that went round far): to margin about xy. Whether it grew."""
        if self.holds(xy, inset):
            return False
        res = self.resolution
        self._grow(max(math.ceil((self.origin[0] - (xy[0] - margin)) / res), 0),
                   max(math.ceil((self.origin[1] - (xy[1] - margin)) / res), 0),
                   max(math.ceil((xy[0] + margin - self.origin[0]) / res) - self.cols, 0),
                   max(math.ceil((xy[1] + margin - self.origin[1]) / res) - self.rows, 0))
        return True

    def _grow(self, left: int, below: int, right: int, above: int):
        """Unseen cells added on each side, the score kept where it was."""
        res = self.resolution
        grid = np.zeros((self.rows + below + above, self.cols + left + right))
        grid[below:below + self.rows, left:left + self.cols] = self.score.reshape(
            self.rows, self.cols)
        self.origin = (self.origin[0] - left * res, self.origin[1] - below * res)
        self.rows, self.cols = grid.shape
        self.score = grid.ravel()

    def _flat(self, x, y):
        i = np.floor((x - self.origin[0]) / self.resolution).astype(np.int64)
        j = np.floor((y - self.origin[1]) / self.resolution).astype(np.int64)
        inside = (i >= 0) & (i < self.cols) & (j >= 0) & (j < self.rows)
        return (j * self.cols + i)[inside]

    def add(self, ranges, angle_min: float, angle_increment: float, range_max: float, pose):
        """One scan (REP-117 ranges: +inf nothing within range_max, nan / -inf no reading)
        from the sensor at pose (x, y, yaw), drawn out to MAX_REACH at most."""
        r = np.asarray(ranges, float)
        angles = pose[2] + angle_min + angle_increment * np.arange(len(r))
        if len(r) > MAX_BEAMS:                      # a denser scan: every k-th beam
            k = -(-len(r) // MAX_BEAMS)
            r, angles = r[::k], angles[::k]
        reach = min(float(range_max), MAX_REACH)
        hit = np.isfinite(r) & (r < range_max) & (r <= reach)
        free_to = np.where(hit, r, np.where(np.isposinf(r) | np.isfinite(r), reach, 0.0))
        n = int(reach / self.resolution)
        if self._steps is None or len(self._steps) != n:
            self._steps = (np.arange(n) + 0.5) * self.resolution
        c, s = np.cos(angles), np.sin(angles)
        t = self._steps[None, :]
        crossed = t < (free_to[:, None] - self.resolution)
        miss = np.unique(self._flat((pose[0] + c[:, None] * t)[crossed],
                                    (pose[1] + s[:, None] * t)[crossed]))
        hits = np.unique(self._flat(pose[0] + c[hit] * r[hit], pose[1] + s[hit] * r[hit]))
        # no miss next to a return: a beam that grazes a wall crosses the wall's cells just
        # short of its own return, and would wipe out what the beams that hit them found
        miss = miss[~np.isin(miss, self._around(hits), assume_unique=True)]
        self.score[miss] -= MISS
        self.score[hits] += HIT
        np.clip(self.score, LOW, HIGH, out=self.score)

    def _around(self, flat: np.ndarray) -> np.ndarray:
        """The cells flat (flat indices) and their eight neighbours inside the grid."""
        j, i = np.divmod(flat, self.cols)
        dj, di = (a.ravel() for a in np.mgrid[-1:2, -1:2])
        jj, ii = j[:, None] + dj[None, :], i[:, None] + di[None, :]
        inside = (jj >= 0) & (jj < self.rows) & (ii >= 0) & (ii < self.cols)
        return np.unique((jj * self.cols + ii)[inside])

    def plan(self, goal, start, robot_radius: float) -> tuple[np.ndarray, str | None]:
        """A plan on what the grid holds now (core/plan.py's GridPlanner at the grid's
        resolution): (points from start to goal, None), or (no points, why none). When what
        the robot has seen closes every way inside the box, the way may lead out of it (a
        maze's corridor round the box's edge): the box is grown by MARGIN on every side and
        the plan made again, GROWTHS times in the grid's life at most (a goal walled in
        does not grow it without end)."""
        while True:
            planner = GridPlanner(self.cells(), self.origin, self.resolution, robot_radius,
                                  self.resolution)
            problem = planner.set_goal(goal)
            if problem:
                return np.zeros((0, 2)), problem
            points = planner.plan(start)
            if len(points) or self.growths_left == 0:
                return points, None
            self.growths_left -= 1
            edge = int(math.ceil(MARGIN / self.resolution))
            self._grow(edge, edge, edge, edge)

    def cells(self) -> np.ndarray:
        """int8 [row, column]: 100 occupied, 0 seen free, -1 not seen."""
        out = np.full(self.score.shape, -1, np.int8)
        out[self.score < 0] = 0
        out[self.score >= OCCUPIED] = 100
        return out.reshape(self.rows, self.cols)
