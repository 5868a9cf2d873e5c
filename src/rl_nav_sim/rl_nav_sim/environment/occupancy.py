"""A world's static obstacles as an occupancy grid (nav_msgs/OccupancyGrid's layout), for
viewers: what a map server would give for the room, in the odometry frame.

    cells, origin = occupancy_grid(world, resolution=0.05)
    cells.shape == (rows, columns); cells[j, i] is the cell at
        x = origin[0] + (i + 0.5) * resolution, y = origin[1] + (j + 0.5) * resolution
    100 = occupied (inside an obstacle, or outside an enclosed room's walls), 0 = free

Moving obstacles are not in it (they move).
"""

from __future__ import annotations

import math

import numpy as np
from PIL import Image, ImageDraw

from rl_nav_sim.environment.world import World

OCCUPIED, FREE = 100, 0


def occupancy_grid(world: World, resolution: float = 0.05,
                   margin: float = 0.1) -> tuple[np.ndarray, tuple[float, float]]:
    """(cells int8 (rows, columns), origin (x, y) of the lower-left corner); the grid spans
    the room plus `margin` on every side."""
    if not (resolution > 0 and math.isfinite(resolution)):
        raise ValueError(f'resolution must be a positive number, got {resolution}')
    sx, sy = world.size
    columns = max(int(math.ceil((sx + 2 * margin) / resolution)), 1)
    rows = max(int(math.ceil((sy + 2 * margin) / resolution)), 1)
    origin = (-margin, -margin)
    # rasterised with PIL (cells are pixels, row j = y): ~1 ms for a 8 m room at 5 cm
    image = Image.new('L', (columns, rows), 0)
    draw = ImageDraw.Draw(image)

    def px(x, y):     # world point -> PIL pixel coordinates (pixel i spans [i, i + 1))
        return ((x - origin[0]) / resolution, (y - origin[1]) / resolution)
    for poly in world.polygons():
        draw.polygon([px(x, y) for x, y in poly], fill=1)
    for cx, cy, r in world.circles():
        (x0, y0), (x1, y1) = px(cx - r, cy - r), px(cx + r, cy + r)
        draw.ellipse([x0, y0, x1, y1], fill=1)
    occupied = np.asarray(image, bool).copy()
    if world.enclosed:
        x = origin[0] + (np.arange(columns) + 0.5) * resolution
        y = origin[1] + (np.arange(rows) + 0.5) * resolution
        occupied[:, (x < 0) | (x > sx)] = True
        occupied[(y < 0) | (y > sy), :] = True
    cells = np.where(occupied, OCCUPIED, FREE).astype(np.int8)
    return cells, origin
