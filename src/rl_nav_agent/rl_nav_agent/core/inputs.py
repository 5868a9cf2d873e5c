"""Checks of incoming LaserScan, Odometry and OccupancyGrid values, before they are used
(pure).

    problem, note = scan_problem(ranges, angle_min, angle_max, angle_increment, range_min,
                                 range_max, n_intensities)
    problem, quaternion = odom_problem(position, quaternion)
    problem = map_problem(resolution, width, height, n_cells, origin)

A `problem` (a sentence) means: skip the message, log why. A `note` means: use it, but say
so (a blocked lidar, intensities of another length). Odometry with a quaternion of norm
other than 1 is used normalised (the note says so); a zero or non-finite one is a problem.
The limits follow docs/CONTRACT.md and REP-117.
"""

from __future__ import annotations

import math

import numpy as np

MAX_BEAMS = 100_000


def scan_problem(ranges, angle_min: float, angle_max: float, angle_increment: float,
                 range_min: float, range_max: float, n_intensities: int = 0,
                 max_beams: int = MAX_BEAMS) -> tuple[str | None, str | None]:
    n = len(ranges)
    if n == 0:
        return 'no beams', None
    if n > max_beams:
        return f'{n} beams (more than {max_beams})', None
    if not all(map(math.isfinite, (angle_min, angle_max, angle_increment, range_min,
                                   range_max))):
        return (f'non-finite geometry (angle_min {angle_min}, angle_max {angle_max}, '
                f'angle_increment {angle_increment}, range {range_min}..{range_max})'), None
    if angle_increment <= 0:
        return f'angle_increment {angle_increment} (must be > 0: counter-clockwise)', None
    if not 0 <= range_min < range_max:
        return f'range_min {range_min}, range_max {range_max} (need 0 <= min < max)', None
    last = angle_min + angle_increment * (n - 1)
    if abs(last - angle_max) > 1.5 * angle_increment:
        return (f'angle_max {angle_max:.4f} does not fit {n} beams from angle_min '
                f'{angle_min:.4f} by {angle_increment:.6f} (last beam at {last:.4f})'), None
    if n * angle_increment > 2 * math.pi + 1.5 * angle_increment:
        return f'{n} beams of {angle_increment:.6f} rad cover more than a full turn', None
    r = np.asarray(ranges, np.float64)
    neg_inf = np.isneginf(r)
    valid = np.isinf(r) | ((r >= range_min) & (r <= range_max))   # NaN compares False
    if not valid.any():
        return ('no usable reading (every beam NaN or outside range_min..range_max, e.g. '
                f'{r[0]:g})'), None
    notes = []
    if neg_inf.all():
        notes.append('every beam reads -inf (too close): lidar blocked? counted as contact')
    if n_intensities and n_intensities != n:
        notes.append(f'{n_intensities} intensities for {n} beams (intensities ignored)')
    return None, '; '.join(notes) or None


def odom_problem(position, quaternion) -> tuple[str | None, tuple | None]:
    """(problem, quaternion to use); a note-worthy quaternion is normalised."""
    values = list(position) + list(quaternion)
    if not all(map(math.isfinite, values)):
        return f'non-finite pose (position {tuple(position)}, orientation {tuple(quaternion)})', \
            None
    norm = math.sqrt(sum(q * q for q in quaternion))
    if norm < 1e-6:
        return 'zero orientation quaternion', None
    return None, tuple(q / norm for q in quaternion)


def quaternion_note(quaternion) -> str | None:
    norm = math.sqrt(sum(q * q for q in quaternion))
    if math.isfinite(norm) and abs(norm - 1.0) > 1e-3:
        return f'orientation quaternion of norm {norm:.3f} (used normalised)'
    return None


def map_problem(resolution: float, width: int, height: int, n_cells: int,
                origin) -> str | None:
    """An occupancy grid's problem (skip it), or None: it needs a positive finite
    resolution, exactly width x height cells (at least one) and a finite origin (x, y)."""
    if not (resolution > 0 and math.isfinite(resolution)):
        return f'resolution {resolution} is not a positive number'
    if width * height == 0 or n_cells != width * height:
        return f'{n_cells} cells for a {width} x {height} grid'
    if not all(map(math.isfinite, origin)):
        return 'origin is not finite'
    return None
