"""The kinematic simulator's core: its lidar against lidar.py and closed forms, exact
unicycle motion, the bumper, episodes from the same seeds as Simulator, its parameters."""

import math
import pathlib

import numpy as np
import pytest
import yaml

from rl_nav_sim.nodes import kinematic_params
from rl_nav_sim.environment.episode import ResetError
from rl_nav_sim.kinematic.simulator import KinematicConfig, KinematicSim, arc, moving_position
from rl_nav_sim.physics.lidar import Lidar, LidarConfig
from rl_nav_sim.kinematic.ray_lidar import RayLidar, RayLidarConfig
from rl_nav_sim.environment.sampling import EVAL_SEED_BASE
from rl_nav_sim.physics.simulator import Simulator
from rl_nav_sim.environment.world import World, resolve_world

ROOT = pathlib.Path(__file__).resolve().parents[3]
EXACT = RayLidarConfig(noise_std=0.0, range_min=0.0, range_max=100.0)


@pytest.mark.parametrize('fov', [2 * math.pi, 1.5 * math.pi, 1.0])
def test_ray_lidar_agrees_with_the_span_based_lidar(fov):
    """Two independent implementations, on 20 random poses in an obstacle world."""
    world = resolve_world('random_obstacles', seed=5)
    segs, circles = world.segments(), world.circles()
    ray = RayLidar(RayLidarConfig(beams=181, fov=fov, noise_std=0.0, range_min=0.0,
                                  range_max=30.0))
    span = Lidar(LidarConfig(beams=181, fov=fov, range_min=0.0, range_max=30.0))
    np.testing.assert_allclose(ray.cfg.beam_angles(), span.config.beam_angles(), atol=1e-12)
    rng = np.random.default_rng(0)
    sim = KinematicSim(world)
    checked = 0
    while checked < 20:
        pose = (*rng.uniform(0.2, 7.8, 2), rng.uniform(-math.pi, math.pi))
        if sim.clearance([pose[:2]])[0] < 0.05:
            continue                     # inside an obstacle: both are undefined there
        a = ray.distances(pose, segs, circles)
        b = span.cast([pose[:2]], [pose[2]], segs, circles=circles, add_noise=False)[0]
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-7)
        checked += 1


def test_ray_lidar_closed_form_room_and_limits():
    world = World(name='room', size=(8.0, 8.0))
    ray = RayLidar(EXACT)
    d = ray.distances((4.0, 4.0, 0.0), world.segments(), world.circles())
    angles = EXACT.beam_angles()
    expected = 4.0 / np.maximum(np.abs(np.cos(angles)), np.abs(np.sin(angles)))
    np.testing.assert_allclose(d, expected, atol=1e-9)
    # REP-117 limits: beyond range_max -> +inf, closer than range_min -> -inf
    near = RayLidar(RayLidarConfig(beams=3, fov=0.2, noise_std=0.0, range_min=0.5,
                                   range_max=6.0))
    scan = near.scan((7.7, 4.0, 0.0), world.segments(), world.circles())
    assert np.all(np.isneginf(scan))
    far = RayLidar(RayLidarConfig(beams=3, fov=0.2, noise_std=0.0, range_max=3.0))
    assert np.all(np.isposinf(far.scan((1.0, 4.0, 0.0), world.segments(), world.circles())))
    assert far.scan((1.0, 4.0, 0.0), world.segments(), world.circles()).dtype == np.float32


def test_laser_offset_shifts_the_origin_and_noise_is_seeded():
    world = World(name='room', size=(8.0, 8.0))
    fwd = RayLidar(RayLidarConfig(beams=3, fov=0.2, noise_std=0.0, x_offset=0.1,
                                  range_max=10.0))
    assert fwd.distances((4.0, 4.0, 0.0), world.segments(), world.circles())[1] == \
        pytest.approx(3.9)
    noisy = [RayLidar(RayLidarConfig(noise_std=0.05), np.random.default_rng(3)).scan(
        (4.0, 4.0, 0.3), world.segments(), world.circles()) for _ in range(2)]
    np.testing.assert_array_equal(noisy[0], noisy[1])
    exact = RayLidar(RayLidarConfig(noise_std=0.0)).scan((4.0, 4.0, 0.3), world.segments(),
                                                         world.circles())
    diff = (noisy[0] - exact)[np.isfinite(exact) & np.isfinite(noisy[0])]
    assert 0.03 < diff.std() < 0.07


def test_arc_is_exact_and_closes_a_full_circle():
    pose = (1.0, 2.0, 0.5)
    x, y, th = arc(pose, 0.4, 0.8, 2 * math.pi / 0.8)
    assert (x, y) == (pytest.approx(1.0, abs=1e-9), pytest.approx(2.0, abs=1e-9))
    assert math.cos(th - 0.5) == pytest.approx(1.0)
    x, y, th = arc(pose, 0.4, 0.8, math.pi / 0.8)     # half a circle of radius 0.5
    assert math.hypot(x - 1.0, y - 2.0) == pytest.approx(1.0)
    expected = (1.0 + 0.6 * math.cos(0.5), 2.0 + 0.6 * math.sin(0.5))
    assert arc(pose, 0.3, 0.0, 2.0)[:2] == pytest.approx(expected)


def test_velocity_lag_distance_is_the_closed_form():
    world = World(name='big', size=(20.0, 20.0), start=(2.0, 10.0, 0.0), goal=(18.0, 10.0))
    tau, T, v = 0.05, 2.0, 0.5
    sim = KinematicSim(world, KinematicConfig(velocity_time_constant=tau))
    sim.reset(seed=1)
    for _ in range(20):
        obs = sim.step(v, 0.0)
    expected = v * (T - tau * (1 - math.exp(-T / tau)))
    assert obs.pose[0] - 2.0 == pytest.approx(expected, abs=1e-9)
    assert obs.twist[0] == pytest.approx(v * (1 - math.exp(-T / tau)))
    assert obs.time == pytest.approx(T) and not obs.contact


def test_bumper_stops_at_the_wall_without_penetrating_and_lets_the_robot_turn_away():
    world = World(name='room', size=(4.0, 4.0), start=(2.0, 2.0, 0.0), goal=(0.5, 0.5))
    sim = KinematicSim(world, KinematicConfig(min_start_goal_distance=0.0))
    sim.reset(seed=0)
    contacts = []
    for _ in range(60):
        obs = sim.step(0.5, 0.0)
        contacts.append(obs.contact)
        assert 4.0 - obs.pose[0] >= 0.18 - 1e-6          # never inside the wall
    assert any(contacts) and contacts[-1]
    assert obs.pose[0] == pytest.approx(4.0 - 0.18, abs=1e-4)
    assert obs.twist == (0.0, 0.0)
    assert obs.scan[len(obs.scan) // 2] < 0.2            # the wall, straight ahead
    for _ in range(16):                                  # turn around on the spot
        obs = sim.step(0.0, 2.0)
    assert obs.pose[0] == pytest.approx(4.0 - 0.18, abs=1e-4)
    for _ in range(5):
        obs = sim.step(0.5, 0.0)
    assert obs.pose[0] < 3.7 and not obs.contact


def test_nonfinite_commands_stop_the_robot_and_limits_clamp():
    world = World(name='big', size=(20.0, 20.0), start=(2.0, 10.0, 0.0), goal=(18.0, 10.0))
    sim = KinematicSim(world, KinematicConfig(velocity_time_constant=0.0))
    sim.reset(seed=1)
    assert sim.step(5.0, -9.0).twist == (0.5, -2.0)
    assert sim.step(math.nan, 0.0).twist == (0.0, 0.0)
    assert sim.step(0.1, math.inf).twist == (0.0, 0.0)


def test_episodes_match_simulator_for_the_same_seeds():
    """Same worlds, starts and goals as rl_nav_sim: cross-simulator evaluation compares
    like with like."""
    kin = KinematicSim('random_obstacles')
    ref = Simulator('random_obstacles')
    for seed in range(EVAL_SEED_BASE, EVAL_SEED_BASE + 5):
        a, b = kin.reset(seed=seed), ref.reset(0, seed=seed)
        assert a.start == b.start and a.goal == b.goal
        np.testing.assert_array_equal(kin.world.segments(), ref.arenas[0].world.segments())


def test_moving_obstacles_go_back_and_forth():
    path = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 1.0]])
    speed = 0.5                                           # 3 m of path: 6 s one way
    np.testing.assert_allclose(moving_position(path, speed, 2.0), [1.0, 0.0])
    np.testing.assert_allclose(moving_position(path, speed, 5.0), [2.0, 0.5])
    np.testing.assert_allclose(moving_position(path, speed, 7.0), [2.0, 0.5])  # coming back
    np.testing.assert_allclose(moving_position(path, speed, 12.0), [0.0, 0.0])
    sim = KinematicSim('moving_obstacles')
    first = sim.circles_now().copy()
    for _ in range(10):
        sim.step(0.0, 0.0)
    assert len(first) > len(sim._circles)
    assert not np.allclose(first, sim.circles_now())


def test_bad_resets_and_configs_are_refused_with_reasons():
    sim = KinematicSim('empty_room')
    with pytest.raises(ResetError, match='no_such_world'):
        sim.reset(world='no_such_world')
    with pytest.raises(ResetError, match='inside or within'):
        sim.reset(start=(0.05, 0.05, 0.0))
    with pytest.raises(ResetError, match='finite'):
        sim.reset(start=(1.0, math.nan, 0.0))
    assert sim.world.name == 'empty_room'
    with pytest.raises(ValueError, match='max_move'):
        KinematicConfig(max_move=0.5)
    with pytest.raises(ValueError, match='beams'):
        RayLidarConfig(beams=1)
    with pytest.raises(ValueError, match='range_min < range_max'):
        RayLidarConfig(range_min=3.0, range_max=2.0)


def test_config_yaml_carries_exactly_the_node_defaults():
    data = yaml.safe_load((ROOT / 'src/rl_nav_sim/config/kinematic_sim.yaml').read_text())
    values = data['/**']['ros__parameters']
    assert values == {p.name: p.default for p in kinematic_params.PARAMS}
    assert all(p.description for p in kinematic_params.PARAMS)
    v = dict(values)
    kinematic_params.check(v)
    assert kinematic_params.lidar_config(v) == RayLidarConfig()
    assert kinematic_params.kinematic_config(v) == KinematicConfig(max_start_goal_distance=1e9)
    with pytest.raises(ValueError, match='sensor_qos'):
        kinematic_params.check({**v, 'sensor_qos': 'fast'})
