"""Procedural worlds from a seed: empty room, random obstacles, maze, moving obstacles, and
the places robots work in: an office (rooms off a corridor, joined by doors), a forest of
thin poles with narrow gaps, and a crowd of discs that move at varied speeds, straight,
wandering or across the room.

Each generator is deterministic in (spec, seed). A YAML world file selects one with
`procedural: {generator: <name>, <parameters>}`; unknown parameters are errors.
"""

from __future__ import annotations

import math

import numpy as np

from rl_nav_sim.environment.world import Box, Circle, MovingObstacle, World, WorldError

DEFAULTS = {
    'empty_room': {'size': [8.0, 8.0]},
    'random_obstacles': {'size': [8.0, 8.0], 'count': 30, 'min_size': 0.2, 'max_size': 0.6,
                         'circle_fraction': 0.4, 'margin': 0.6},
    'maze': {'rows': 4, 'cols': 4, 'cell_size': 2.0, 'wall_thickness': 0.1,
             'extra_openings': 2},
    'moving_obstacles': {'size': [8.0, 8.0], 'count': 10, 'min_size': 0.2, 'max_size': 0.5,
                         'circle_fraction': 0.5, 'margin': 0.6, 'moving_count': 4,
                         'moving_radius': 0.25, 'moving_speed': 0.3},
    # rooms on both sides of a corridor, a door from each onto it and some between
    # neighbours; desks and cabinets inside, clear of the walls (the doors stay reachable);
    # `bands` such floors stacked, joined by doors between back-to-back rooms
    'office': {'cols': 3, 'bands': 1, 'room_size': 3.0, 'corridor_width': 1.5,
               'wall_thickness': 0.1, 'door_width': 0.9, 'side_door_fraction': 0.5, 'furniture': 2,
               'furniture_min': 0.4, 'furniture_max': 0.9, 'furniture_margin': 0.8},
    # thin poles, every gap between two poles (or a pole and a wall) at least min_gap:
    # 0.54 m is 1.5 times the default robot's width
    'forest': {'size': [8.0, 8.0], 'count': 60, 'min_radius': 0.05, 'max_radius': 0.15,
               'min_gap': 0.54},
    # discs moving at speeds in [min_speed, max_speed]: some straight back and forth, some
    # wandering through `waypoints` random points, some crossing the room through its centre
    'crowd': {'size': [8.0, 8.0], 'count': 8, 'min_radius': 0.15, 'max_radius': 0.3,
              'min_speed': 0.1, 'max_speed': 0.5, 'waypoints': 4, 'crossing_fraction': 0.35,
              'wander_fraction': 0.35, 'statics': 4},
}


def _params(generator: str, spec: dict, source: str) -> dict:
    params = dict(DEFAULTS[generator])
    for key, value in spec.items():
        if key == 'generator':
            continue
        if key not in params:
            raise WorldError(f'{source}: field procedural.{key}: unknown parameter of '
                             f"'{generator}' (allowed: {sorted(params)})")
        default = params[key]
        if isinstance(default, list):
            ok = (isinstance(value, list) and len(value) == len(default)
                  and all(isinstance(v, (int, float)) and v > 0 for v in value))
        elif isinstance(default, int):
            ok = isinstance(value, int) and not isinstance(value, bool) and value >= 0
        else:
            ok = (isinstance(value, (int, float)) and not isinstance(value, bool)
                  and math.isfinite(value) and value >= 0)
        if not ok:
            raise WorldError(f'{source}: field procedural.{key}: invalid value {value!r} '
                             f'(default {default!r})')
        params[key] = value
    return params


def _scatter(rng: np.random.Generator, size, count, min_size, max_size, circle_fraction,
             margin) -> list:
    """Obstacles uniformly in the room, keeping `margin` from the walls."""
    obstacles = []
    sx, sy = size
    for _ in range(count):
        extent = rng.uniform(min_size, max_size)
        cx = rng.uniform(margin, sx - margin)
        cy = rng.uniform(margin, sy - margin)
        if rng.random() < circle_fraction:
            obstacles.append(Circle((float(cx), float(cy)), float(extent / 2)))
        else:
            w, h = extent, rng.uniform(min_size, max_size)
            obstacles.append(Box((float(cx), float(cy)), (float(w), float(h)),
                                 float(rng.uniform(-math.pi, math.pi))))
    return obstacles


def empty_room(p, rng, name, seed) -> World:
    return World(name=name, size=tuple(p['size']), seed=seed)


def random_obstacles(p, rng, name, seed) -> World:
    obstacles = _scatter(rng, p['size'], p['count'], p['min_size'], p['max_size'],
                         p['circle_fraction'], p['margin'])
    return World(name=name, size=tuple(p['size']), obstacles=obstacles, seed=seed)


def maze(p, rng, name, seed) -> World:
    """A perfect maze (randomised depth-first search) with a few extra openings."""
    rows, cols, cell, t = p['rows'], p['cols'], float(p['cell_size']), p['wall_thickness']
    # walls between cells: horizontal[r][c] is the wall above cell (r, c), r in 1..rows-1
    horizontal = np.ones((rows + 1, cols), dtype=bool)
    vertical = np.ones((rows, cols + 1), dtype=bool)
    visited = np.zeros((rows, cols), dtype=bool)
    stack = [(int(rng.integers(rows)), int(rng.integers(cols)))]
    visited[stack[0]] = True
    while stack:
        r, c = stack[-1]
        options = [(dr, dc) for dr, dc in ((1, 0), (-1, 0), (0, 1), (0, -1))
                   if 0 <= r + dr < rows and 0 <= c + dc < cols and not visited[r + dr, c + dc]]
        if not options:
            stack.pop()
            continue
        dr, dc = options[int(rng.integers(len(options)))]
        if dr:
            horizontal[max(r, r + dr), c] = False
        else:
            vertical[r, max(c, c + dc)] = False
        visited[r + dr, c + dc] = True
        stack.append((r + dr, c + dc))
    for _ in range(p['extra_openings']):   # loops make it a corridor network, not a tree
        if rng.random() < 0.5 and rows > 1:
            horizontal[int(rng.integers(1, rows)), int(rng.integers(cols))] = False
        elif cols > 1:
            vertical[int(rng.integers(rows)), int(rng.integers(1, cols))] = False
    obstacles = []
    for r in range(1, rows):
        for c in range(cols):
            if horizontal[r, c]:
                obstacles.append(Box(((c + 0.5) * cell, r * cell), (cell + t, t)))
    for r in range(rows):
        for c in range(1, cols):
            if vertical[r, c]:
                obstacles.append(Box((c * cell, (r + 0.5) * cell), (t, cell + t)))
    return World(name=name, size=(cols * cell, rows * cell), obstacles=obstacles,
                 wall_thickness=t, seed=seed)


def moving_obstacles(p, rng, name, seed) -> World:
    sx, sy = p['size']
    statics = _scatter(rng, p['size'], p['count'], p['min_size'], p['max_size'],
                       p['circle_fraction'], p['margin'])
    moving = []
    r = float(p['moving_radius'])
    for _ in range(p['moving_count']):
        a = (float(rng.uniform(r + 0.2, sx - r - 0.2)), float(rng.uniform(r + 0.2, sy - r - 0.2)))
        b = (float(rng.uniform(r + 0.2, sx - r - 0.2)), float(rng.uniform(r + 0.2, sy - r - 0.2)))
        moving.append(MovingObstacle(r, float(p['moving_speed']), (a, b)))
    return World(name=name, size=(float(sx), float(sy)), obstacles=statics, moving=moving,
                 seed=seed)


def _wall_with_door(start, end, t: float, door: float | None, rng) -> list:
    """Boxes of an axis-aligned wall from start to end, with a gap of width `door` at a
    random place at least 0.3 m from either end (None: no door)."""
    (x0, y0), (x1, y1) = start, end
    length = abs(x1 - x0) + abs(y1 - y0)
    horizontal = y0 == y1
    pieces = [(0.0, length)]
    if door is not None and length > door + 0.6:
        mid = float(rng.uniform(0.3 + door / 2, length - 0.3 - door / 2))
        pieces = [(0.0, mid - door / 2), (mid + door / 2, length)]
    boxes = []
    for a, b in pieces:
        if b - a <= 1e-6:
            continue
        c = (a + b) / 2
        if horizontal:
            boxes.append(Box((min(x0, x1) + c, y0), (b - a + t, t)))
        else:
            boxes.append(Box((x0, min(y0, y1) + c), (t, b - a + t)))
    return boxes


def office(p, rng, name, seed) -> World:
    """`bands` floors of (rooms, corridor, rooms) stacked in y; the back walls of two bands'
    rooms are shared, with a door between back-to-back rooms at side_door_fraction and at
    least one per shared wall (so every room is reachable)."""
    cols, room, cw, t = p['cols'], float(p['room_size']), float(p['corridor_width']), \
        float(p['wall_thickness'])
    door = float(p['door_width'])
    band = 2 * room + cw
    bands = max(p['bands'], 1)
    sx, sy = cols * room, bands * band
    rows = [b * band + y for b in range(bands) for y in (0.0, room + cw)]   # rooms' y0
    obstacles = []
    for b in range(bands):                           # the corridors' walls, a door per room
        for y_wall in (b * band + room, b * band + room + cw):
            for c in range(cols):
                obstacles += _wall_with_door((c * room, y_wall), ((c + 1) * room, y_wall), t,
                                             door, rng)
    for y0 in rows:                                  # walls between neighbouring rooms
        for c in range(1, cols):
            side = door if rng.random() < p['side_door_fraction'] else None
            obstacles += _wall_with_door((c * room, y0), (c * room, y0 + room), t, side, rng)
    for b in range(1, bands):                        # shared back walls between bands
        forced = int(rng.integers(cols))
        for c in range(cols):
            back = door if c == forced or rng.random() < p['side_door_fraction'] else None
            obstacles += _wall_with_door((c * room, b * band), ((c + 1) * room, b * band), t,
                                         back, rng)
    m = float(p['furniture_margin'])
    for y0 in rows:                                  # furniture clear of every wall
        for c in range(cols):
            for _ in range(p['furniture']):
                w, h = (float(rng.uniform(p['furniture_min'], p['furniture_max']))
                        for _ in range(2))
                if rng.random() < 0.5:
                    w, h = h, w
                lo_x, hi_x = c * room + m + w / 2, (c + 1) * room - m - w / 2
                lo_y, hi_y = y0 + m + h / 2, y0 + room - m - h / 2
                if lo_x >= hi_x or lo_y >= hi_y:
                    continue
                obstacles.append(Box((float(rng.uniform(lo_x, hi_x)),
                                      float(rng.uniform(lo_y, hi_y))), (w, h)))
    return World(name=name, size=(sx, sy), obstacles=obstacles, wall_thickness=t, seed=seed)


def forest(p, rng, name, seed) -> World:
    """Poles placed by rejection: a candidate is kept when its gap to every kept pole and to
    the walls is at least min_gap; up to 100 candidates per pole wanted. The candidates are
    drawn at once (radius, x, y each, in the order one draw at a time would take them) and
    each pole kept strikes out the later candidates too close to it: the same poles as
    trying the candidates one by one, in a few array operations per pole."""
    sx, sy = p['size']
    gap = float(p['min_gap'])
    draws = rng.random((100 * p['count'], 3))
    lo, hi = float(p['min_radius']), float(p['max_radius'])
    r = lo + (hi - lo) * draws[:, 0]
    x = (r + gap) + ((sx - r - gap) - (r + gap)) * draws[:, 1]
    y = (r + gap) + ((sy - r - gap) - (r + gap)) * draws[:, 2]
    alive = np.ones(len(r), bool)
    kept, i = [], 0
    while len(kept) < p['count']:
        ahead = np.flatnonzero(alive[i:])
        if not len(ahead):
            break
        i += int(ahead[0])
        kept.append(Circle((float(x[i]), float(y[i])), float(r[i])))
        rest = slice(i + 1, None)
        alive[rest] &= np.hypot(x[rest] - x[i], y[rest] - y[i]) - r[rest] - r[i] >= gap
        i += 1
    return World(name=name, size=(float(sx), float(sy)), obstacles=kept, seed=seed)


def crowd(p, rng, name, seed) -> World:
    sx, sy = p['size']
    statics = _scatter(rng, p['size'], p['statics'], 0.2, 0.5, 0.5, 0.6)
    moving = []
    for _ in range(p['count']):
        r = float(rng.uniform(p['min_radius'], p['max_radius']))

        def point(lo=r + 0.2):
            return (float(rng.uniform(lo, sx - lo)), float(rng.uniform(lo, sy - lo)))
        kind = rng.random()
        if kind < p['crossing_fraction']:        # from one side, through the centre, across
            a = float(rng.uniform(-math.pi, math.pi))
            reach = min(sx, sy) / 2 - r - 0.2
            cx, cy = sx / 2, sy / 2
            path = ((cx + reach * math.cos(a), cy + reach * math.sin(a)),
                    (cx - reach * math.cos(a), cy - reach * math.sin(a)))
        elif kind < p['crossing_fraction'] + p['wander_fraction']:
            path = tuple(point() for _ in range(max(p['waypoints'], 2)))
        else:
            path = (point(), point())
        speed = float(rng.uniform(p['min_speed'], p['max_speed']))
        moving.append(MovingObstacle(r, speed, path))
    return World(name=name, size=(float(sx), float(sy)), obstacles=statics, moving=moving,
                 seed=seed)


GENERATORS = {'empty_room': empty_room, 'random_obstacles': random_obstacles, 'maze': maze,
              'moving_obstacles': moving_obstacles, 'office': office, 'forest': forest,
              'crowd': crowd}


def generate(spec: dict, seed: int = 0, source: str = '<procedural>', name: str = '') -> World:
    """Build the world described by a `procedural:` mapping for this seed."""
    generator = spec.get('generator')
    if generator not in GENERATORS:
        raise WorldError(f'{source}: field procedural.generator: expected one of '
                         f'{sorted(GENERATORS)}, got {generator!r}')
    params = _params(generator, spec, source)
    rng = np.random.default_rng([int(seed), 0x5EED])
    return GENERATORS[generator](params, rng, name or generator, int(seed))
