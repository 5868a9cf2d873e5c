"""Worlds: static walls and obstacles, moving obstacles, loaded from YAML or generated.

A `World` is pure geometry in the world frame (REP-103: metres, x forward / y left,
counter-clockwise angles in radians). Every static shape is also flattened into line
segments and circles, the form the lidar and clearance computations work on.

World file (YAML), every field validated; an error names the file and the field:

    name: two_boxes            # optional, defaults to the file stem
    size: [8.0, 6.0]           # room extent in x and y, m; the room spans [0, sx] x [0, sy]
    enclosed: true             # walls around the room (default true)
    wall_thickness: 0.1        # m (default 0.1)
    obstacles:                 # optional
      - {type: box, center: [2, 3], size: [1, 0.5], angle: 0.3}
      - {type: circle, center: [5, 2], radius: 0.4}
      - {type: polygon, points: [[1, 1], [2, 1], [1.5, 2]]}
      - {type: wall, start: [4, 0], end: [4, 4], thickness: 0.1}
    moving:                    # optional: circles going back and forth along waypoints
      - {radius: 0.25, speed: 0.4, waypoints: [[1, 5], [7, 5]]}
    start: [1.0, 1.0, 0.0]     # optional fixed start pose x, y, theta
    goal: [7.0, 5.0]           # optional fixed goal x, y

or a procedural world (see procedural.py): `procedural: {generator: random_obstacles, ...}`,
or a mix of worlds: `mix: {random_obstacles: 2, maze: 1, office: 1}` (name or file: weight);
each seed draws one of them by weight (mix_family) and gets that world of that seed.
"""

from __future__ import annotations

import math
import pathlib
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import yaml


class WorldError(ValueError):
    """A world description is malformed; the message names the source and the field."""


@dataclass(frozen=True)
class Box:
    center: tuple[float, float]
    size: tuple[float, float]
    angle: float = 0.0

    def corners(self) -> np.ndarray:
        hx, hy = self.size[0] / 2.0, self.size[1] / 2.0
        local = np.array([[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]])
        c, s = math.cos(self.angle), math.sin(self.angle)
        rot = np.array([[c, -s], [s, c]])
        return local @ rot.T + np.asarray(self.center)


@dataclass(frozen=True)
class Circle:
    center: tuple[float, float]
    radius: float


@dataclass(frozen=True)
class Polygon:
    points: tuple[tuple[float, float], ...]   # convex, any winding


@dataclass(frozen=True)
class MovingObstacle:
    radius: float
    speed: float                              # m/s along the path
    waypoints: tuple[tuple[float, float], ...]


@dataclass
class World:
    name: str
    size: tuple[float, float]
    obstacles: list = field(default_factory=list)      # Box | Circle | Polygon
    moving: list = field(default_factory=list)         # MovingObstacle
    enclosed: bool = True
    wall_thickness: float = 0.1
    start: tuple[float, float, float] | None = None
    goal: tuple[float, float] | None = None
    seed: int = 0                                      # generator seed (0 for files)

    # ---- flattened geometry -------------------------------------------------------------
    def polygons(self) -> list[np.ndarray]:
        """Every static obstacle but circles as an (N, 2) vertex array, walls included."""
        polys = []
        if self.enclosed:
            sx, sy, t = self.size[0], self.size[1], self.wall_thickness
            polys += [Box((sx / 2, -t / 2), (sx + 2 * t, t)).corners(),
                      Box((sx / 2, sy + t / 2), (sx + 2 * t, t)).corners(),
                      Box((-t / 2, sy / 2), (t, sy)).corners(),
                      Box((sx + t / 2, sy / 2), (t, sy)).corners()]
        for ob in self.obstacles:
            if isinstance(ob, Box):
                polys.append(ob.corners())
            elif isinstance(ob, Polygon):
                polys.append(np.asarray(ob.points, dtype=float))
        return polys

    def segments(self) -> np.ndarray:
        """All static edges as an (S, 4) array of x0, y0, x1, y1."""
        segs = []
        for poly in self.polygons():
            if _signed_area(poly) < 0:       # wind counter-clockwise (lidar culls back faces)
                poly = poly[::-1]
            nxt = np.roll(poly, -1, axis=0)
            segs.append(np.hstack([poly, nxt]))
        return np.vstack(segs) if segs else np.zeros((0, 4))

    def circles(self) -> np.ndarray:
        """Static circles as an (C, 3) array of cx, cy, r."""
        rows = [(c.center[0], c.center[1], c.radius) for c in self.obstacles
                if isinstance(c, Circle)]
        return np.asarray(rows, dtype=float).reshape(-1, 3)


def _signed_area(poly: np.ndarray) -> float:
    x, y = poly[:, 0], poly[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


# ---- loading and validation -------------------------------------------------------------

def _fail(source: str, where: str, problem: str):
    raise WorldError(f'{source}: field {where}: {problem}')


def _number(value, source, where, positive=False, nonneg=False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        _fail(source, where, f'expected a number, got {value!r}')
    value = float(value)
    if not math.isfinite(value):
        _fail(source, where, f'must be finite, got {value}')
    if positive and value <= 0:
        _fail(source, where, f'must be > 0, got {value}')
    if nonneg and value < 0:
        _fail(source, where, f'must be >= 0, got {value}')
    return value


def _vector(value, n, source, where, positive=False) -> tuple:
    if not isinstance(value, (list, tuple)) or len(value) != n:
        _fail(source, where, f'expected a list of {n} numbers, got {value!r}')
    return tuple(_number(v, source, f'{where}[{i}]', positive=positive)
                 for i, v in enumerate(value))


def _mapping(value, source, where) -> dict:
    if not isinstance(value, dict):
        _fail(source, where, f'expected a mapping, got {type(value).__name__}')
    return value


def _check_keys(item: dict, allowed: set, source, where):
    unknown = sorted(set(item) - allowed)
    if unknown:
        _fail(source, f'{where}.{unknown[0]}', f'unknown field (allowed: {sorted(allowed)})')


def _convex(points: np.ndarray) -> bool:
    d1 = np.roll(points, -1, axis=0) - points
    d2 = np.roll(d1, -1, axis=0)
    cross = d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]
    return bool(np.all(cross >= -1e-12) or np.all(cross <= 1e-12))


def _obstacle(item, source, where):
    item = _mapping(item, source, where)
    kind = item.get('type')
    if kind == 'box':
        _check_keys(item, {'type', 'center', 'size', 'angle'}, source, where)
        return Box(_vector(item.get('center'), 2, source, f'{where}.center'),
                   _vector(item.get('size'), 2, source, f'{where}.size', positive=True),
                   _number(item.get('angle', 0.0), source, f'{where}.angle'))
    if kind == 'circle':
        _check_keys(item, {'type', 'center', 'radius'}, source, where)
        return Circle(_vector(item.get('center'), 2, source, f'{where}.center'),
                      _number(item.get('radius'), source, f'{where}.radius', positive=True))
    if kind == 'polygon':
        _check_keys(item, {'type', 'points'}, source, where)
        pts = item.get('points')
        if not isinstance(pts, list) or len(pts) < 3:
            _fail(source, f'{where}.points', 'expected a list of at least 3 [x, y] points')
        points = tuple(_vector(p, 2, source, f'{where}.points[{i}]') for i, p in enumerate(pts))
        arr = np.asarray(points)
        if abs(_signed_area(arr)) < 1e-9:
            _fail(source, f'{where}.points', 'polygon has zero area')
        if not _convex(arr):
            _fail(source, f'{where}.points', 'polygon must be convex (split it into several)')
        return Polygon(points)
    if kind == 'wall':
        _check_keys(item, {'type', 'start', 'end', 'thickness'}, source, where)
        a = np.asarray(_vector(item.get('start'), 2, source, f'{where}.start'))
        b = np.asarray(_vector(item.get('end'), 2, source, f'{where}.end'))
        t = _number(item.get('thickness', 0.1), source, f'{where}.thickness', positive=True)
        length = float(np.linalg.norm(b - a))
        if length < 1e-9:
            _fail(source, f'{where}.end', 'wall has zero length (start == end)')
        mid = (a + b) / 2
        return Box((float(mid[0]), float(mid[1])), (length, t),
                   math.atan2(b[1] - a[1], b[0] - a[0]))
    _fail(source, f'{where}.type',
          f"expected one of 'box', 'circle', 'polygon', 'wall', got {kind!r}")


def _moving(item, source, where) -> MovingObstacle:
    item = _mapping(item, source, where)
    _check_keys(item, {'radius', 'speed', 'waypoints'}, source, where)
    wps = item.get('waypoints')
    if not isinstance(wps, list) or len(wps) < 2:
        _fail(source, f'{where}.waypoints', 'expected a list of at least 2 [x, y] points')
    return MovingObstacle(
        _number(item.get('radius'), source, f'{where}.radius', positive=True),
        _number(item.get('speed'), source, f'{where}.speed', nonneg=True),
        tuple(_vector(p, 2, source, f'{where}.waypoints[{i}]') for i, p in enumerate(wps)))


WORLD_KEYS = {'name', 'size', 'enclosed', 'wall_thickness', 'obstacles', 'moving', 'start',
              'goal', 'procedural', 'mix'}
# the built-in families a policy is evaluated in (worlds/*.yaml less the empty room and the
# mix of them): held-out seeds of each stay out of training, in a mix too
FAMILIES = ('random_obstacles', 'maze', 'warehouse', 'moving_obstacles', 'office', 'forest',
            'crowd')
MIX_SALT = 0x313                # the family draw's stream, apart from the worlds' own


def mix_family(weights: dict, seed: int) -> str:
    """The family a world mix gives a seed: drawn by weight from a stream of the seed's
    own, so one seed is always the same family (and the family's world of that seed)."""
    names = sorted(weights)
    p = np.array([float(weights[n]) for n in names])
    rng = np.random.default_rng([int(seed), MIX_SALT])
    return names[int(rng.choice(len(names), p=p / p.sum()))]


def _mix(data, source: str, seed: int | None) -> World:
    weights = _mapping(data, source, 'mix')
    if not weights:
        _fail(source, 'mix', 'expected at least one family: weight')
    for family, weight in weights.items():
        _number(weight, source, f'mix.{family}', positive=True)
    family = mix_family(weights, seed or 0)
    world = resolve_world(str(family), seed=seed, mixed=False)
    return world


def world_from_dict(data: Any, source: str = '<dict>', seed: int | None = None,
                    allow_mix: bool = True) -> World:
    """Validate a parsed world description and build the World (procedural ones too; for
    a mix, the world of the family the seed draws)."""
    data = _mapping(data, source, '<top level>')
    _check_keys(data, WORLD_KEYS, source, '<top level>')
    name = data.get('name', pathlib.Path(source).stem)
    if not isinstance(name, str) or not name:
        _fail(source, 'name', f'expected a non-empty string, got {name!r}')
    if 'mix' in data:
        if not allow_mix:
            _fail(source, 'mix', 'a family of a world mix cannot be a mix itself')
        return _mix(data['mix'], source, seed)
    if 'procedural' in data:
        from rl_nav_sim.environment.procedural import generate   # avoid an import cycle
        spec = _mapping(data['procedural'], source, 'procedural')
        return generate(spec, seed=seed or 0, source=source, name=name)
    if 'size' not in data:
        _fail(source, 'size', 'missing (room extent [sx, sy] in m)')
    size = _vector(data['size'], 2, source, 'size', positive=True)
    enclosed = data.get('enclosed', True)
    if not isinstance(enclosed, bool):
        _fail(source, 'enclosed', f'expected true or false, got {enclosed!r}')
    thickness = _number(data.get('wall_thickness', 0.1), source, 'wall_thickness', positive=True)
    obstacles = data.get('obstacles', []) or []
    if not isinstance(obstacles, list):
        _fail(source, 'obstacles', 'expected a list')
    moving = data.get('moving', []) or []
    if not isinstance(moving, list):
        _fail(source, 'moving', 'expected a list')
    start = data.get('start')
    goal = data.get('goal')
    return World(
        name=name, size=size, enclosed=enclosed, wall_thickness=thickness,
        obstacles=[_obstacle(o, source, f'obstacles[{i}]') for i, o in enumerate(obstacles)],
        moving=[_moving(m, source, f'moving[{i}]') for i, m in enumerate(moving)],
        start=None if start is None else _vector(start, 3, source, 'start'),
        goal=None if goal is None else _vector(goal, 2, source, 'goal'))


def load_world(path: str | pathlib.Path, seed: int | None = None,
               allow_mix: bool = True) -> World:
    """Load and validate a world file; WorldError names the file and the bad field."""
    path = pathlib.Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise WorldError(f'{path}: cannot read world file ({exc.strerror})') from exc
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise WorldError(f'{path}: not valid YAML ({exc})') from exc
    return world_from_dict(data, source=str(path), seed=seed, allow_mix=allow_mix)


def builtin_worlds_dir() -> pathlib.Path:
    """The worlds/ folder: beside the package in a source tree, else share/rl_nav_sim."""
    source_tree = pathlib.Path(__file__).resolve().parents[2] / 'worlds'
    if source_tree.is_dir():
        return source_tree
    try:
        from ament_index_python.packages import get_package_share_directory
        return pathlib.Path(get_package_share_directory('rl_nav_sim')) / 'worlds'
    except Exception:   # not installed through ament: nothing built in
        return source_tree


def resolve_world(name_or_path: str, seed: int | None = None, mixed: bool = True) -> World:
    """A built-in world by name ('random_obstacles') or a path to a YAML world file.
    mixed: False refuses a world mix (a mix's families are not mixes)."""
    candidate = pathlib.Path(name_or_path)
    if candidate.suffix in ('.yaml', '.yml') or candidate.exists():
        return load_world(candidate, seed=seed, allow_mix=mixed)
    path = builtin_worlds_dir() / f'{name_or_path}.yaml'
    if not path.exists():
        known = sorted(p.stem for p in builtin_worlds_dir().glob('*.yaml'))
        raise WorldError(f"world '{name_or_path}': no such file and not a built-in world "
                         f'(built-in: {", ".join(known)})')
    return load_world(path, seed=seed, allow_mix=mixed)
