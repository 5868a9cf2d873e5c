"""The world families: every built-in one makes solvable episodes (the expert planner finds
a path for the robot from start to goal on 100 held-out and 100 training seeds), and the
families added for places robots work keep what they promise (the forest's narrowest gap,
the office's doors, the crowd's speeds and paths)."""

import math

import numpy as np
import pytest

from rl_nav_sim.environment.planning import CostToGo
from rl_nav_sim.environment.procedural import generate
from rl_nav_sim.environment.sampling import EVAL_SEEDS, sample_start_goal, training_seed
from rl_nav_sim.environment.world import builtin_worlds_dir, resolve_world

# the families; worlds/*_large.yaml are large variants of the maze and office generators for
# following a plan (tests/test_plan_following.py checks 10 held-out seeds of each)
FAMILIES_ALL = sorted(p.stem for p in builtin_worlds_dir().glob('*.yaml')
                      if p.stem != 'mixed' and not p.stem.endswith('_large'))
FAMILIES = FAMILIES_ALL
RADIUS = 0.18                     # both simulators' default footprint
START_CLEARANCE, MIN_DISTANCE = 0.35, 2.0   # and their default episode sampling


def episode(family: str, seed: int):
    """The world and (start, goal) both simulators make for a reset with this seed."""
    world = resolve_world(family, seed)
    sg = sample_start_goal(world, np.random.default_rng([seed, 0]), START_CLEARANCE,
                           MIN_DISTANCE)
    return world, sg


def test_the_families_robots_work_in_are_built_in():
    assert {'empty_room', 'random_obstacles', 'maze', 'moving_obstacles', 'warehouse',
            'office', 'forest', 'crowd'} <= set(FAMILIES)


@pytest.mark.parametrize('family', FAMILIES)
def test_every_episode_of_a_family_is_solvable_by_the_expert_planner(family):
    rng = np.random.default_rng(1)
    training = [training_seed(rng) for _ in range(100)]
    unsolvable = []
    for seed in [*EVAL_SEEDS, *training]:
        world, sg = episode(family, seed)
        if not CostToGo(world, sg.goal, RADIUS).reachable(sg.start[:2]):
            unsolvable.append(seed)
    assert not unsolvable, f'{family}: no path for the robot in episodes of seeds {unsolvable}'


def test_offices_of_two_floors_are_joined_through_the_shared_back_walls():
    spec = {'generator': 'office', 'cols': 3, 'bands': 2}
    unsolvable = []
    for seed in EVAL_SEEDS[:50]:
        world = generate(spec, seed)
        assert world.size == (9.0, 15.0)
        sg = sample_start_goal(world, np.random.default_rng([seed, 0]), START_CLEARANCE,
                               MIN_DISTANCE)
        if not CostToGo(world, sg.goal, RADIUS).reachable(sg.start[:2]):
            unsolvable.append(seed)
    assert not unsolvable, unsolvable
    # from the lowest room's corner to the highest's (furniture keeps 0.8 m off the walls)
    for seed in EVAL_SEEDS[:10]:
        world = generate(spec, seed)
        assert CostToGo(world, (0.5, 14.5), RADIUS).reachable((0.5, 0.5)), seed


def test_the_planner_check_can_fail():
    """The same check on a world with the goal walled off says so."""
    world = generate({'generator': 'empty_room', 'size': [6.0, 4.0]}, seed=0)
    from rl_nav_sim.environment.world import Box
    world.obstacles.append(Box((3.0, 2.0), (0.1, 4.0)))
    assert not CostToGo(world, (5.0, 2.0), RADIUS).reachable((1.0, 2.0))


@pytest.mark.parametrize('generator', ['office', 'forest', 'crowd'])
def test_new_generators_are_deterministic_per_seed(generator):
    a, b, c = (generate({'generator': generator}, seed=s) for s in (11, 11, 12))
    assert a.obstacles == b.obstacles and a.moving == b.moving
    assert (a.obstacles, a.moving) != (c.obstacles, c.moving)


def test_every_gap_of_the_forest_is_at_least_min_gap():
    for seed in range(20):
        world = generate({'generator': 'forest'}, seed=seed)
        poles = np.array([(o.center[0], o.center[1], o.radius) for o in world.obstacles])
        assert len(poles) == 60, seed                # dense: the count asked for
        d = np.linalg.norm(poles[:, None, :2] - poles[None, :, :2], axis=-1)
        gaps = d - poles[:, None, 2] - poles[None, :, 2]
        np.fill_diagonal(gaps, np.inf)
        assert gaps.min() >= 0.54 - 1e-9, (seed, gaps.min())
        sx, sy = world.size
        walls = np.minimum.reduce([poles[:, 0], sx - poles[:, 0], poles[:, 1],
                                   sy - poles[:, 1]]) - poles[:, 2]
        assert walls.min() >= 0.54 - 1e-9
        assert gaps.min() < 0.7                      # and some gaps are that narrow


def test_every_office_room_opens_onto_the_corridor():
    """From the corridor's middle the planner reaches the middle of a free cell in every
    room: each has a door, and the furniture leaves the way to it."""
    for seed in range(10):
        world = generate({'generator': 'office'}, seed=seed)
        room, cw = 3.0, 1.5
        field = CostToGo(world, (world.size[0] / 2, room + cw / 2), RADIUS)
        for c in range(3):
            for y0 in (0.0, room + cw):
                # a point of the room 0.4 m from its outer wall: clear of the furniture
                y = y0 + 0.4 if y0 == 0.0 else y0 + room - 0.4
                assert field.reachable(((c + 0.5) * room, y)), (seed, c, y0)


def test_the_crowd_moves_at_varied_speeds_straight_wandering_and_across():
    kinds = set()
    for seed in range(10):
        world = generate({'generator': 'crowd'}, seed=seed)
        assert len(world.moving) == 8
        for m in world.moving:
            assert 0.1 <= m.speed <= 0.5 and 0.15 <= m.radius <= 0.3
            centre = np.array(world.size) / 2
            if len(m.waypoints) > 2:
                kinds.add('wander')
            elif math.isclose(np.linalg.norm(np.mean(m.waypoints, axis=0) - centre), 0.0,
                              abs_tol=1e-6):
                kinds.add('across')
            else:
                kinds.add('straight')
        speeds = [m.speed for m in world.moving]
        assert max(speeds) - min(speeds) > 0.1
    assert kinds == {'wander', 'across', 'straight'}


def test_a_world_mix_gives_each_seed_one_family_by_weight(tmp_path):
    from rl_nav_sim.environment.world import WorldError, load_world, mix_family
    weights = {'maze': 1, 'forest': 3}
    draws = [mix_family(weights, s) for s in range(2000)]
    assert 0.7 < draws.count('forest') / len(draws) < 0.8
    assert draws == [mix_family(weights, s) for s in range(2000)]     # a seed's family
    for seed in (3, 4, 1_000_005):
        mixed = resolve_world('mixed', seed)
        alone = resolve_world(mixed.name, seed)          # that family's world of that seed
        assert mixed.obstacles == alone.obstacles and mixed.moving == alone.moving
    assert {resolve_world('mixed', s).name for s in range(60)} == {
        'random_obstacles', 'maze', 'moving_obstacles', 'office', 'forest', 'crowd'}
    nested = tmp_path / 'nested.yaml'
    nested.write_text('mix: {mixed: 1}\n')
    with pytest.raises(WorldError, match='cannot be a mix itself'):
        load_world(nested, seed=1)
    bad = tmp_path / 'bad.yaml'
    bad.write_text('mix: {maze: -1}\n')
    with pytest.raises(WorldError, match='mix.maze'):
        load_world(bad, seed=1)


def test_the_families_evaluated_are_the_built_in_worlds_but_the_empty_room_and_the_mix():
    from rl_nav_sim.environment.world import FAMILIES
    assert set(FAMILIES) == set(FAMILIES_ALL) - {'empty_room'}
