"""Simulator core: kinematics, limits, collisions, contacts, multi-robot, moving obstacles."""

import math

import numpy as np
import pytest

from rl_nav_sim.physics.robot import RobotConfig, clamp_command
from rl_nav_sim.physics.simulator import ResetError, SimConfig, Simulator
from rl_nav_sim.environment.world import Box, MovingObstacle, World

ROOM = World(name='room', size=(10.0, 10.0))


def drive(sim, command, steps):
    for _ in range(steps):
        obs = sim.step([command] * sim.n)
    return obs


def test_straight_line_distance_follows_the_acceleration_ramp():
    sim = Simulator(ROOM)
    sim.reset(0, start=(2.0, 5.0, 0.0), goal=(8.0, 5.0))
    obs = drive(sim, (0.5, 0.0), 20)            # 2 s of sim time at 0.5 m/s
    assert obs.time == pytest.approx(2.0)
    # 2.5 m/s^2 reached in 4 substeps of 0.05 s: 0.125, 0.25, 0.375 m/s lose 0.0375 m
    assert obs.poses[0, 0] - 2.0 == pytest.approx(1.0 - 0.0375, abs=1e-6)
    assert obs.poses[0, 1] == pytest.approx(5.0, abs=1e-9)
    assert obs.twists[0] == pytest.approx([0.5, 0.0])


def test_turning_in_place_and_arcs():
    sim = Simulator(ROOM)
    sim.reset(0, start=(5.0, 5.0, 0.0), goal=(8.0, 8.0))
    obs = drive(sim, (0.0, 1.0), 10)
    # 10 rad/s^2: 1 rad/s after 2 substeps (0.05 s, 0.5 rad/s first): lag 0.025 rad
    assert obs.poses[0, 2] == pytest.approx(1.0 - 0.025, abs=1e-6)
    assert np.hypot(*(obs.poses[0, :2] - 5.0)) < 1e-6
    sim.reset(0, start=(5.0, 5.0, 0.0), goal=(8.0, 8.0))
    obs = drive(sim, (0.3, 0.5), 30)            # an arc of radius 0.6 m
    centre = np.array([5.0, 5.6])
    assert np.hypot(*(obs.poses[0, :2] - centre)) == pytest.approx(0.6, abs=0.01)


def test_velocity_and_wheel_limits():
    cfg = RobotConfig()
    assert clamp_command(cfg, 5.0, 0.0) == (cfg.max_linear_velocity, 0.0)
    assert clamp_command(cfg, -5.0, 0.0) == (-cfg.max_linear_velocity, 0.0)
    assert clamp_command(cfg, 0.0, -9.0) == (0.0, -cfg.max_angular_velocity)
    v, w = clamp_command(cfg, 0.5, 2.0)
    assert max(abs(v - w * cfg.wheel_base / 2), abs(v + w * cfg.wheel_base / 2)) \
        <= cfg.max_wheel_speed + 1e-12
    tight = RobotConfig(max_wheel_speed=0.3)
    v, w = clamp_command(tight, 0.5, 2.0)
    assert max(abs(v - w * 0.08), abs(v + w * 0.08)) == pytest.approx(0.3)
    assert w / v == pytest.approx(4.0)          # curvature kept


def test_over_limit_and_nan_commands():
    sim = Simulator(ROOM)
    sim.reset(0, start=(2.0, 5.0, 0.0), goal=(8.0, 5.0))
    obs = drive(sim, (50.0, 0.0), 10)
    assert obs.twists[0, 0] == pytest.approx(0.5)
    sim.reset(0, start=(2.0, 5.0, 0.0), goal=(8.0, 5.0))
    obs = drive(sim, (math.nan, 1.0), 10)
    assert obs.poses[0] == pytest.approx([2.0, 5.0, 0.0])
    obs = drive(sim, (0.2, math.inf), 10)
    assert obs.poses[0] == pytest.approx([2.0, 5.0, 0.0])


def test_collision_with_a_wall_is_detected_and_stops_the_robot():
    sim = Simulator(ROOM)
    sim.reset(0, start=(9.0, 5.0, 0.0), goal=(2.0, 5.0))
    obs = drive(sim, (0.5, 0.0), 5)
    assert not obs.contact[0]
    obs = drive(sim, (0.5, 0.0), 30)
    assert obs.contact[0]
    assert 15 <= obs.contact_count[0] <= 20      # contact from about 1.6 s on
    # never through the wall: penetration stays below one substep of travel (0.025 m)
    assert obs.poses[0, 0] <= 10.0 - sim.robot_cfg.radius + 0.025
    assert obs.clearance[0] == 0.0
    sim.reset(0, start=(5.0, 5.0, 0.0), goal=(2.0, 2.0))
    obs = sim.step([(0.0, 0.0)])
    assert not obs.contact[0] and obs.contact_count[0] == 0
    assert obs.clearance[0] == math.inf          # nothing within range_max
    sim.reset(0, start=(2.0, 5.0, 0.0), goal=(8.0, 8.0))
    assert sim.observe().clearance[0] == pytest.approx(2.0 - 0.18)


def test_collision_with_an_obstacle_box():
    world = World(name='box', size=(10.0, 10.0), obstacles=[Box((6.0, 5.0), (1.0, 1.0))])
    sim = Simulator(world)
    sim.reset(0, start=(4.0, 5.0, 0.0), goal=(8.0, 8.0))
    obs = drive(sim, (0.5, 0.0), 40)
    assert obs.contact[0]
    assert obs.poses[0, 0] == pytest.approx(5.5 - 0.18, abs=0.025)


def test_reset_is_deterministic_per_seed_and_regenerates_procedural_worlds():
    a, b = Simulator('random_obstacles', seed=1), Simulator('random_obstacles', seed=2)
    ra, rb = a.reset(0, seed=42), b.reset(0, seed=42)
    assert ra.start == rb.start and ra.goal == rb.goal
    np.testing.assert_array_equal(a.arenas[0].segments, b.arenas[0].segments)
    np.testing.assert_array_equal(a.observe().scans, b.observe().scans)
    rc = a.reset(0, seed=43)
    assert rc.start != ra.start
    assert not np.array_equal(a.arenas[0].segments, b.arenas[0].segments)
    assert rc.episode_id == ra.episode_id + 1


def test_reset_refuses_a_start_inside_an_obstacle_and_unknown_worlds():
    world = World(name='box', size=(10.0, 10.0), obstacles=[Box((6.0, 5.0), (1.0, 1.0))])
    sim = Simulator(world)
    with pytest.raises(ResetError, match='inside or within'):
        sim.reset(0, start=(6.0, 5.0, 0.0))
    with pytest.raises(ResetError, match='not a built-in world'):
        Simulator('empty_room').reset(0, world='no_such_world')


def test_several_robots_in_separate_arenas_step_together():
    sim = Simulator('random_obstacles', n_robots=3, seed=3)
    assert len(sim.arenas) == 3
    worlds = [a.segments for a in sim.arenas]
    assert not np.array_equal(worlds[0], worlds[1])
    obs = sim.step([(0.2, 0.0), (0.0, 0.5), (0.0, 0.0)])
    assert obs.scans.shape == (3, 360)
    assert obs.twists[0, 0] > 0 and obs.twists[1, 1] > 0 and obs.twists[2, 0] == 0
    # each robot's scan is the one it would have alone in its arena
    for i, arena in enumerate(sim.arenas):
        alone = sim.lidar.cast(obs.poses[i:i + 1, :2], obs.poses[i:i + 1, 2], arena.segments,
                               circles=arena.circles)
        np.testing.assert_allclose(obs.scans[i], alone[0])


def test_robots_in_a_shared_arena_see_each_other():
    sim = Simulator(ROOM, n_robots=2, config=SimConfig(shared_arena=True))
    sim.reset(0, start=(3.0, 5.0, 0.0), goal=(1.0, 1.0))
    sim.reset(1, start=(5.0, 5.0, math.pi), goal=(9.0, 9.0))
    obs = sim.observe()
    ahead = 180                               # beam at 0 rad for a 360-beam full circle
    assert obs.scans[0, ahead] == pytest.approx(2.0 - 0.18)
    assert obs.scans[1, ahead] == pytest.approx(2.0 - 0.18)
    with pytest.raises(ResetError, match='shared arena'):
        sim.reset(0, world='empty_room')


def test_moving_obstacles_go_back_and_forth():
    world = World(name='m', size=(10.0, 10.0),
                  moving=[MovingObstacle(0.3, 1.0, ((2.0, 8.0), (6.0, 8.0)))])
    sim = Simulator(world)
    sim.reset(0, start=(2.0, 2.0, 0.0), goal=(8.0, 2.0))
    xs = []
    for _ in range(100):
        sim.step([(0.0, 0.0)])
        xs.append(sim.arenas[0].moving_circles()[0, 0])
    xs = np.array(xs)
    assert xs.max() == pytest.approx(6.0, abs=0.06) and xs.min() < 2.2
    assert np.all(np.abs(np.diff(xs)) <= 0.1 + 1e-9)        # 1 m/s * 0.1 s
    # and the lidar sees it
    sim.reset(0, start=(2.0, 6.0, math.pi / 2), goal=(8.0, 2.0))
    obs = sim.observe()
    assert obs.scans[0, 180] == pytest.approx(2.0 - 0.3, abs=1e-6)   # straight ahead (+y)
