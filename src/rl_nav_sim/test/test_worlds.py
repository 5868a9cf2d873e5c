"""World files: validation with errors naming file and field; procedural worlds; sampling."""

import math

import numpy as np
import pytest
import yaml

from rl_nav_sim.environment.procedural import generate
from rl_nav_sim.environment.sampling import (EVAL_SEEDS, SamplingError, clearance,
                                             nearest_circle_distance, nearest_segment_distance,
                                             sample_start_goal, training_seed)
from rl_nav_sim.environment.world import (Box, Circle, Polygon, World, WorldError,
                                          builtin_worlds_dir, load_world, resolve_world)


def write(tmp_path, data, name='w.yaml'):
    path = tmp_path / name
    path.write_text(data if isinstance(data, str) else yaml.safe_dump(data))
    return path


def test_a_full_world_file_loads(tmp_path):
    path = write(tmp_path, {
        'size': [6, 4], 'wall_thickness': 0.2,
        'obstacles': [{'type': 'box', 'center': [1, 1], 'size': [0.5, 0.5], 'angle': 0.3},
                      {'type': 'circle', 'center': [3, 2], 'radius': 0.4},
                      {'type': 'polygon', 'points': [[4, 1], [5, 1], [4.5, 2]]},
                      {'type': 'wall', 'start': [2, 0], 'end': [2, 2]}],
        'moving': [{'radius': 0.2, 'speed': 0.5, 'waypoints': [[1, 3], [5, 3]]}],
        'start': [0.5, 3.5, 0.0], 'goal': [5.5, 0.5]})
    world = load_world(path)
    assert world.name == 'w' and world.size == (6.0, 4.0)
    kinds = [type(o) for o in world.obstacles]
    assert kinds == [Box, Circle, Polygon, Box]
    wall = world.obstacles[3]
    assert wall.size == pytest.approx((2.0, 0.1)) and wall.angle == pytest.approx(math.pi / 2)
    assert len(world.polygons()) == 4 + 3            # 4 room walls + box, polygon, wall
    assert world.segments().shape == (4 * 4 + 4 + 3 + 4, 4)
    assert world.start == (0.5, 3.5, 0.0) and world.goal == (5.5, 0.5)


@pytest.mark.parametrize('data,field', [
    ({'obstacles': []}, 'size'),
    ({'size': [4, -1]}, 'size[1]'),
    ({'size': [4, 4], 'obstacles': [{'type': 'circle', 'center': [1, 1], 'radius': 0}]},
     'obstacles[0].radius'),
    ({'size': [4, 4], 'obstacles': [{'type': 'triangle'}]}, 'obstacles[0].type'),
    ({'size': [4, 4], 'obstacles': [{'type': 'box', 'center': [1, 1], 'size': [1, 1],
                                     'colour': 'red'}]}, 'obstacles[0].colour'),
    ({'size': [4, 4], 'obstacles': [{'type': 'polygon',
                                     'points': [[0, 0], [2, 0], [1, 0.2], [2, 2], [0, 2]]}]},
     'obstacles[0].points'),
    ({'size': [4, 4], 'obstacles': [{'type': 'box', 'center': [1, 'x'], 'size': [1, 1]}]},
     'obstacles[0].center[1]'),
    ({'size': [4, 4], 'moving': [{'radius': 0.2, 'speed': 1, 'waypoints': [[1, 1]]}]},
     'moving[0].waypoints'),
    ({'size': [4, 4], 'start': [1, 1]}, 'start'),
    ({'size': [4, 4], 'obstacles': [{'type': 'wall', 'start': [1, 1], 'end': [1, 1]}]},
     'obstacles[0].end'),
    ({'size': [4, 4], 'gravity': 9.8}, '<top level>.gravity'),
    ({'procedural': {'generator': 'random_obstacles', 'count': -3}}, 'procedural.count'),
    ({'procedural': {'generator': 'random_obstacles', 'colour': 1}}, 'procedural.colour'),
    ({'procedural': {'generator': 'cave'}}, 'procedural.generator'),
])
def test_malformed_world_names_the_file_and_the_field(tmp_path, data, field):
    path = write(tmp_path, data, 'bad_world.yaml')
    with pytest.raises(WorldError) as err:
        load_world(path)
    assert str(path) in str(err.value)
    assert f'field {field}' in str(err.value)


def test_unreadable_and_non_yaml_files(tmp_path):
    with pytest.raises(WorldError, match='cannot read'):
        load_world(tmp_path / 'missing.yaml')
    with pytest.raises(WorldError, match='not valid YAML'):
        load_world(write(tmp_path, 'size: [1, 2\nobstacles: ]'))
    with pytest.raises(WorldError, match='expected a mapping'):
        load_world(write(tmp_path, '- 1\n- 2\n'))


def test_builtin_worlds_load_and_include_the_required_kinds():
    names = {p.stem for p in builtin_worlds_dir().glob('*.yaml')}
    assert {'empty_room', 'random_obstacles', 'maze', 'moving_obstacles'} <= names
    for name in names:
        world = resolve_world(name, seed=5)
        assert world.segments().shape[1] == 4
    assert len(resolve_world('random_obstacles', seed=5).obstacles) == 30
    assert len(resolve_world('moving_obstacles', seed=5).moving) == 4
    with pytest.raises(WorldError, match='built-in: '):
        resolve_world('atlantis')


@pytest.mark.parametrize('generator', ['empty_room', 'random_obstacles', 'maze',
                                       'moving_obstacles'])
def test_procedural_worlds_are_deterministic_per_seed(generator):
    a = generate({'generator': generator}, seed=11)
    b = generate({'generator': generator}, seed=11)
    c = generate({'generator': generator}, seed=12)
    np.testing.assert_array_equal(a.segments(), b.segments())
    assert a.obstacles == b.obstacles and a.moving == b.moving
    if generator != 'empty_room':
        assert a.obstacles != c.obstacles


def test_maze_is_connected():
    """Every cell of a generated maze is reachable from every other (flood fill)."""
    world = generate({'generator': 'maze', 'rows': 5, 'cols': 6, 'cell_size': 1.5}, seed=3)
    rows, cols, cell = 5, 6, 1.5
    centres = [((c + 0.5) * cell, (r + 0.5) * cell) for r in range(rows) for c in range(cols)]

    def open_between(p, q):
        samples = np.linspace(p, q, 30)
        return clearance(world, samples).min() > 0.05

    seen, stack = {0}, [0]
    while stack:
        k = stack.pop()
        r, c = divmod(k, cols)
        for dr, dc in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            rr, cc = r + dr, c + dc
            n = rr * cols + cc
            if 0 <= rr < rows and 0 <= cc < cols and n not in seen \
                    and open_between(centres[k], centres[n]):
                seen.add(n)
                stack.append(n)
    assert len(seen) == rows * cols


def test_start_and_goal_respect_clearance_and_distance():
    world = generate({'generator': 'random_obstacles'}, seed=4)
    rng = np.random.default_rng(0)
    for _ in range(30):
        sg = sample_start_goal(world, rng, min_clearance=0.4, min_distance=3.0)
        pts = np.array([sg.start[:2], sg.goal])
        assert np.all(clearance(world, pts) >= 0.4)
        assert np.hypot(*(pts[1] - pts[0])) >= 3.0


def test_impossible_sampling_is_an_error():
    world = World(name='tiny', size=(1.0, 1.0))
    with pytest.raises(SamplingError, match="world 'tiny'"):
        sample_start_goal(world, np.random.default_rng(0), 0.2, min_distance=5.0)


def test_clearance_is_zero_inside_obstacles_and_exact_outside():
    world = World(name='b', size=(10.0, 10.0), obstacles=[Box((5.0, 5.0), (2.0, 2.0))],
                  enclosed=False)
    d = clearance(world, np.array([[5.0, 5.0], [7.0, 5.0], [7.0, 7.0]]))
    assert d == pytest.approx([0.0, 1.0, math.sqrt(2.0)])


def test_evaluation_seeds_are_never_drawn_for_training():
    rng = np.random.default_rng(0)
    drawn = {training_seed(rng) for _ in range(20000)}
    assert not drawn & set(EVAL_SEEDS)
    assert len(EVAL_SEEDS) == 100


def test_nearest_segment_distance_is_the_least_distance_to_any_segment():
    """Against one point and one segment at a time (the projection clipped to the segment's
    ends), over more points than a chunk holds, a zero-length segment among them."""
    rng = np.random.default_rng(4)
    points = rng.uniform(-1.0, 6.0, (2500, 2))
    segments = np.vstack([rng.uniform(0.0, 5.0, (30, 4)), [[2.0, 2.0, 2.0, 2.0]]])

    def one(p, s):
        a, b = s[:2], s[2:]
        d = b - a
        t = 0.0 if not d.any() else float(np.clip((p - a) @ d / (d @ d), 0.0, 1.0))
        return float(np.hypot(*(p - a - t * d)))
    expected = [min(one(p, s) for s in segments) for p in points[::25]]
    got = nearest_segment_distance(points, segments, chunk=64)[::25]
    np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-12)
    assert nearest_segment_distance(np.array([[2.0, 3.0]]), segments[-1:])[0] == 1.0


def test_nearest_circle_distance_is_the_least_distance_to_any_circle_and_0_inside():
    rng = np.random.default_rng(5)
    points = rng.uniform(-1.0, 6.0, (2500, 2))
    circles = np.column_stack([rng.uniform(0.0, 5.0, (20, 2)), rng.uniform(0.05, 0.5, 20)])
    expected = [max(min(math.hypot(*(p - c[:2])) - c[2] for c in circles), 0.0)
                for p in points[::25]]
    got = nearest_circle_distance(points, circles, chunk=64)[::25]
    np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-12)
    assert nearest_circle_distance(circles[:1, :2], circles)[0] == 0.0
