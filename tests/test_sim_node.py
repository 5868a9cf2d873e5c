"""sim_node at topic level: the real executable, driven over DDS from the test."""

import math

import numpy as np
import pytest
from geometry_msgs.msg import PoseStamped
from rosharness import RosProcess, wait_for
from simclient import LATCHED, SimClient, stamp_ns

pytestmark = pytest.mark.ros

EMPTY = ['-p', 'world:=empty_room', '-p', 'lidar_range_max:=10.0', '-p', 'lidar_range_min:=0.0']
SECOND = 1_000_000_000


def rectangle_ranges(x, y, theta, angles, sx, sy):
    out = []
    for a in angles + theta:
        dx, dy = math.cos(a), math.sin(a)
        ts = [t for t in ((sx - x) / dx if dx > 1e-12 else None,
                          -x / dx if dx < -1e-12 else None,
                          (sy - y) / dy if dy > 1e-12 else None,
                          -y / dy if dy < -1e-12 else None) if t is not None]
        out.append(min(ts))
    return np.array(out)


@pytest.fixture
def sim(ros_processes):
    def start(*ros_args):
        return ros_processes('rl_nav_sim', 'sim_node', ros_args=list(ros_args))
    return start


def test_half_a_metre_per_second_for_two_seconds_moves_odom_one_metre(sim, ros_probe):
    proc = sim(*EMPTY)
    client = SimClient(ros_probe)
    client.wait_ready()
    res = client.reset(use_start=True, start=_pose2d(2.0, 4.0, 0.0), use_goal=True)
    assert res.success, res.message
    t0 = stamp_ns(res.stamp)
    end = t0 + 2 * SECOND
    client.controller = lambda scan: (0.5, 0.0) if stamp_ns(scan.header.stamp) < end else None
    client.command(0.5)            # answers the reset's observation (published before we set it)
    odom = client.odom_at(end)
    # acceleration limit 2.5 m/s^2: 0.0375 m lost while speeding up
    assert odom.pose.pose.position.x - 2.0 == pytest.approx(1.0, abs=0.05)
    assert odom.pose.pose.position.y == pytest.approx(4.0, abs=1e-6)
    assert odom.twist.twist.linear.x == pytest.approx(0.5, abs=1e-6)
    assert odom.header.frame_id == 'odom' and odom.child_frame_id == 'base_link'
    assert proc.running()


def test_scan_matches_the_world(sim, ros_probe):
    sim(*EMPTY)
    client = SimClient(ros_probe)
    client.wait_ready()
    res = client.reset(use_start=True, start=_pose2d(2.0, 3.0, 0.5), use_goal=True)
    scan = client.scan_at(stamp_ns(res.stamp))
    assert scan.header.frame_id == 'laser'
    assert len(scan.ranges) == 360
    assert scan.angle_min == pytest.approx(-math.pi)
    assert scan.angle_increment == pytest.approx(2 * math.pi / 360)
    assert scan.angle_max == pytest.approx(scan.angle_min + 359 * scan.angle_increment)
    assert (scan.range_min, scan.range_max) == (0.0, 10.0)
    assert scan.scan_time == pytest.approx(0.1) and scan.time_increment == 0.0
    angles = scan.angle_min + np.arange(360) * scan.angle_increment
    expected = rectangle_ranges(2.0, 3.0, 0.5, angles, 8.0, 8.0)
    np.testing.assert_allclose(np.array(scan.ranges), expected, atol=1e-5)   # float32


def test_reset_service_and_latched_goal(sim, ros_probe):
    sim('-p', 'world:=random_obstacles')
    client = SimClient(ros_probe)
    client.wait_ready()
    first = client.reset(use_seed=True, seed=123)
    again = client.reset(use_seed=True, seed=123)
    other = client.reset(use_seed=True, seed=124)
    assert first.success and again.success and other.success
    assert again.episode_id == first.episode_id + 1 == other.episode_id - 1
    assert again.start_pose.pose == first.start_pose.pose     # same seed, same episode
    assert other.start_pose.pose != first.start_pose.pose
    # a late subscriber gets the current goal (transient local)
    goals = []
    ros_probe.node.create_subscription(PoseStamped, 'goal_pose', goals.append, LATCHED)
    wait_for(lambda: goals, 10.0, message='latched goal_pose')
    assert goals[-1].pose.position == other.goal_pose.pose.position
    assert goals[-1].header.frame_id == 'odom'
    start = other.start_pose.pose.position
    wait_for(lambda: any(abs(o.pose.pose.position.x - start.x) < 1e-9
                         and abs(o.pose.pose.position.y - start.y) < 1e-9
                         and stamp_ns(o.header.stamp) == stamp_ns(other.stamp)
                         for o in list(client.odoms)),
             10.0, message='odom at the new start pose')
    refused = client.reset(world='atlantis')
    assert not refused.success and "world 'atlantis'" in refused.message
    outside = client.reset(use_start=True, start=_pose2d(-3.0, -3.0, 0.0))
    assert not outside.success and 'obstacle' in outside.message


def test_bad_commands_neither_crash_nor_move_the_robot(sim, ros_probe):
    proc = sim(*EMPTY)
    client = SimClient(ros_probe)
    client.wait_ready()
    res = client.reset(use_start=True, start=_pose2d(4.0, 4.0, 0.0), use_goal=True)
    t0 = stamp_ns(res.stamp)
    bad = [(math.nan, 0.0), (0.3, math.inf), (-math.inf, math.nan)]
    client.controller = lambda scan: bad[len(client.scans) % 3] \
        if stamp_ns(scan.header.stamp) < t0 + SECOND else None
    client.command(math.nan, 0.0)
    odom = client.odom_at(t0 + SECOND)
    assert (odom.pose.pose.position.x, odom.pose.pose.position.y) == (4.0, 4.0)
    assert proc.running()
    # over the limit: clamped to max_linear_velocity
    client.controller = lambda scan: (50.0, 0.0) \
        if stamp_ns(scan.header.stamp) < t0 + 2 * SECOND else None
    client.command(50.0)
    odom = client.odom_at(t0 + 2 * SECOND)
    assert odom.twist.twist.linear.x == pytest.approx(0.5)
    assert proc.stop() == 0
    assert 'rejected non-finite command' in proc.output()


@pytest.mark.alone
def test_realtime_mode_runs_without_commands_and_the_watchdog_stops_the_robot(sim, ros_probe):
    sim(*EMPTY, '-p', 'mode:=realtime', '-p', 'real_time_factor:=20.0',
        '-p', 'cmd_timeout:=0.5')
    client = SimClient(ros_probe)
    client.wait_ready()
    res = client.reset(use_start=True, start=_pose2d(1.0, 4.0, 0.0), use_goal=True)
    t0 = stamp_ns(res.stamp)
    client.command(0.5)                         # once, then silence
    odom = client.odom_at(t0 + 3 * SECOND)      # the clock runs on by itself
    assert odom.twist.twist.linear.x == 0.0     # stopped by the watchdog
    moved = odom.pose.pose.position.x - 1.0
    assert 0.1 < moved < 0.5 * 0.7              # moved for at most cmd_timeout (+ a step)


def test_several_robots_and_namespaces(sim, ros_probe):
    sim(*EMPTY, '-p', 'n_robots:=2', '-r', '__ns:=/fleet')
    a, b = SimClient(ros_probe, '/fleet/robot_0/'), SimClient(ros_probe, '/fleet/robot_1/')
    a.wait_ready()
    b.wait_ready()
    ra = a.reset(use_start=True, start=_pose2d(2.0, 2.0, 0.0), use_goal=True)
    b.reset(use_start=True, start=_pose2d(2.0, 6.0, 0.0), use_goal=True)
    t0 = stamp_ns(ra.stamp)
    end = t0 + SECOND
    a.controller = lambda s: (0.5, 0.0) if stamp_ns(s.header.stamp) < end else None
    b.controller = lambda s: (0.0, 1.0) if stamp_ns(s.header.stamp) < end else None
    a.command(0.5)
    b.command(0.0, 1.0)
    oa, ob = a.odom_at(end), b.odom_at(end)
    assert oa.header.frame_id == 'robot_0/odom' and ob.child_frame_id == 'robot_1/base_link'
    assert oa.pose.pose.position.x > 2.4 and ob.pose.pose.position.x == pytest.approx(2.0)
    assert ob.twist.twist.angular.z == pytest.approx(1.0)


def test_invalid_configuration_exits_with_a_clear_error():
    proc = RosProcess('rl_nav_sim', 'sim_node', ros_args=['-p', 'world:=atlantis'])
    assert proc.wait(timeout=30) == 2
    assert "world 'atlantis'" in proc.output()
    proc = RosProcess('rl_nav_sim', 'sim_node', ros_args=['-p', 'mode:=fast'])
    assert proc.wait(timeout=30) == 2
    assert 'parameter mode' in proc.output()
    proc = RosProcess('rl_nav_sim', 'sim_node', ros_args=['-p', 'lidar_beams:=0'])
    assert proc.wait(timeout=30) == 2                # outside the descriptor's range
    assert 'parameter lidar_beams' in proc.output() and 'Traceback' not in proc.output()


def _pose2d(x, y, theta):
    from geometry_msgs.msg import Pose2D
    return Pose2D(x=x, y=y, theta=theta)


def test_twist_stamped_commands_when_configured(sim, ros_probe):
    sim(*EMPTY, '-p', 'cmd_vel_type:=twist_stamped')
    client = SimClient(ros_probe, stamped=True)
    client.wait_ready()
    res = client.reset(use_start=True, start=_pose2d(2.0, 4.0, 0.0), use_goal=True)
    t0 = stamp_ns(res.stamp)
    client.controller = lambda scan: (0.4, 0.0) if stamp_ns(scan.header.stamp) < t0 + SECOND \
        else None
    client.command(0.4)
    odom = client.odom_at(t0 + SECOND)
    assert odom.twist.twist.linear.x == pytest.approx(0.4)
