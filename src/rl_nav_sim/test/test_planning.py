"""Cost-to-go on a world's static map (environment/planning.py): exact on open ground,
around walls, unreachable behind them, and a descent that leads to the goal."""

import math

import pytest

from rl_nav_sim.environment.planning import CostToGo
from rl_nav_sim.environment.world import world_from_dict

RADIUS = 0.18


def room(obstacles=()):
    return world_from_dict({'size': [6.0, 6.0], 'obstacles': list(obstacles)})


def test_open_room_cost_is_close_to_the_straight_line():
    field = CostToGo(room(), (4.55, 4.55), RADIUS)
    # 8-connected grid distance: between the euclidean length and 1.083 times it
    straight = math.hypot(4.55 - 1.55, 4.55 - 1.55)
    assert straight - 0.15 <= field.cost((1.55, 1.55)) <= straight * 1.09
    assert field.cost((4.55, 4.55)) == 0.0


def test_a_wall_with_a_gap_makes_the_path_go_through_the_gap():
    # wall across x = 3 from y = 0 to y = 5: the only way is the 1 m gap at the top
    world = room([{'type': 'wall', 'start': [3, 0], 'end': [3, 5], 'thickness': 0.1}])
    field = CostToGo(world, (5.0, 1.0), RADIUS)
    cost = field.cost((1.0, 1.0))
    assert math.isfinite(cost)
    detour = math.hypot(2.0, 4.5) * 2          # up to the gap and down again
    assert cost >= detour - 0.3
    path = field.descend((1.0, 1.0), 400)
    assert max(y for _, y in path) > 5.0       # it went through the gap
    assert math.dist(path[-1], (5.0, 1.0)) < 0.1


def test_a_closed_wall_leaves_the_goal_unreachable():
    world = room([{'type': 'wall', 'start': [3, 0], 'end': [3, 6], 'thickness': 0.1}])
    field = CostToGo(world, (5.0, 1.0), RADIUS)
    assert not field.reachable((1.0, 1.0)) and field.reachable((4.5, 3.0))


def test_cells_near_obstacles_are_not_free_and_paths_keep_clear():
    world = room([{'type': 'circle', 'center': [3, 3], 'radius': 0.8}])
    field = CostToGo(world, (5.5, 3.0), RADIUS)
    assert not field.reachable((3.0, 3.0 + 0.8 + RADIUS - 0.05))
    path = field.descend((0.5, 3.0), 400)
    assert min(math.dist(p, (3, 3)) for p in path) >= 0.8 + RADIUS
    assert math.dist(path[-1], (5.5, 3.0)) < 0.1


def test_descent_from_inside_the_margin_starts_at_a_free_neighbour():
    world = room([{'type': 'circle', 'center': [3, 3], 'radius': 0.5}])
    field = CostToGo(world, (5.5, 3.0), RADIUS)
    inside_margin = (3.0, 3.0 + 0.5 + RADIUS - 0.02)
    path = field.descend(inside_margin, 3)
    assert path and all(field.reachable(p) for p in path)


def test_bad_resolution_is_refused():
    with pytest.raises(ValueError, match='resolution'):
        CostToGo(room(), (1, 1), RADIUS, resolution=0.0)
