"""Procedural worlds from a seed: empty room, random obstacles, maze, moving obstacles.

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


GENERATORS = {'empty_room': empty_room, 'random_obstacles': random_obstacles, 'maze': maze,
              'moving_obstacles': moving_obstacles}


def generate(spec: dict, seed: int = 0, source: str = '<procedural>', name: str = '') -> World:
    """Build the world described by a `procedural:` mapping for this seed."""
    generator = spec.get('generator')
    if generator not in GENERATORS:
        raise WorldError(f'{source}: field procedural.generator: expected one of '
                         f'{sorted(GENERATORS)}, got {generator!r}')
    params = _params(generator, spec, source)
    rng = np.random.default_rng([int(seed), 0x5EED])
    return GENERATORS[generator](params, rng, name or generator, int(seed))
