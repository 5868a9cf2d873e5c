"""The simulator contract (docs/CONTRACT.md) checked at topic level against a running
simulator: rl_nav_sim's two simulators in `make test`, any command with
`make conformance SIM="..."`. Every check is generic: it finds free space from the scan
before driving, and assumes nothing about the world, the lidar or the robot's limits
beyond the contract's."""

import math

import pytest
from conftest import needs
from contract_checks import (flat_surface_ahead, odom_problems, rotation_shift, scan_problems,
                             sector_min, stamp_ns, stamp_problems, wrap)
from contract_client import TYPES, finite, pose_of
from geometry_msgs.msg import Pose2D
from rclpy.qos import DurabilityPolicy, ReliabilityPolicy
from rosharness import wait_for

pytestmark = pytest.mark.ros

V = 0.3          # m/s the suite drives at (the contract asks for at least 0.3)
W = 1.0          # rad/s it turns at (at least 1.0)
FREE_AHEAD = 1.2  # m of free space it wants before driving forward
SEED = 1_000_123  # an evaluation seed: a room the agent never trains in


def _free_ahead(scan):
    return sector_min(scan, 0.0, 0.35) > FREE_AHEAD


def _start(sim, seed=SEED):
    """A fresh episode when the simulator can reset, and a scan to start from."""
    if sim.offers('reset'):
        res = sim.reset(use_seed=True, seed=seed)
        assert res.success, f'reset(seed={seed}) refused: {res.message}'
    sim.drive(lambda s: (0.0, 0.0), 0.2)


def _face_free_space(sim):
    if not sim.turn_until(_free_ahead, W):
        pytest.fail(f'found no direction with {FREE_AHEAD} m free ahead while turning '
                    'for 20 s of sim time: the robot does not turn, or the scan does not '
                    'change with the heading')


# ---- required ------------------------------------------------------------------------
def test_required_topics_have_the_contract_types(sim):
    for part in ('scan', 'odom'):
        assert sim.info[part].topic_type == TYPES[part], \
            f'{sim.name(part)} is {sim.info[part].topic_type}, must be {TYPES[part]}'
    assert sim.info['cmd_vel'].topic_type in TYPES['cmd_vel'], \
        f"{sim.name('cmd_vel')} is subscribed as {sim.info['cmd_vel'].topic_type}, must " \
        f"be one of {TYPES['cmd_vel']}"
    for part in ('scan', 'odom'):
        qos = sim.info[part].qos_profile
        assert qos.reliability in (ReliabilityPolicy.RELIABLE, ReliabilityPolicy.BEST_EFFORT)
        assert qos.durability == DurabilityPolicy.VOLATILE, \
            f'{sim.name(part)} is latched (transient local): a subscriber would get an old step'


def test_scans_and_odometry_are_well_formed(sim):
    start = sim.drive(lambda s: (0.0, W), 1.0)
    scans, odoms = sim.since(sim.scans, start), sim.since(sim.odoms, start)
    assert len(scans) >= 5 and len(odoms) >= 5, f'{len(scans)} scans, {len(odoms)} odoms'
    for scan in scans:
        assert not scan_problems(scan), f'scan at {stamp_ns(scan.header.stamp)} ns: ' \
            + '; '.join(scan_problems(scan))
    for odom in odoms:
        assert not odom_problems(odom), '; '.join(odom_problems(odom))
    frames = {(o.header.frame_id, o.child_frame_id) for o in odoms}
    assert len(frames) == 1, f'odometry frames change: {frames}'
    assert len({len(s.ranges) for s in scans}) == 1, 'the beam count changes between scans'


def test_each_step_has_one_stamp_and_time_moves_forward(sim):
    start = sim.drive(lambda s: (0.0, 0.0), 2.0)
    scans = [stamp_ns(m.header.stamp) for m in sim.since(sim.scans, start)]
    sim.odom_at(scans[-1])
    odoms = [stamp_ns(m.header.stamp) for m in sim.since(sim.odoms, start)]
    assert len(scans) >= 5
    if sim.sync == 'latest':
        far = [s for s in scans[:-2] if not any(abs(o - s) <= sim.max_age_ns for o in odoms)]
        assert not far, f'{len(far)} scans have no odometry within {sim.max_age_ns} ns'
        assert all(b > a for a, b in zip(scans, scans[1:])), 'scan stamps do not increase'
        return
    problems = stamp_problems(scans, odoms)
    assert not problems, '; '.join(problems)


def test_forward_command_moves_along_the_heading_in_metres(sim):
    _start(sim)
    _face_free_space(sim)
    scan0, odom0 = sim.latest_pair()
    x0, y0, th0 = pose_of(odom0)
    front0 = sector_min(scan0, 0.0, 0.02)
    sim.drive(lambda s: (V, 0.0), 1.0)
    scan1, odom1 = sim.latest_pair()
    x1, y1, _ = pose_of(odom1)
    along = (x1 - x0) * math.cos(th0) + (y1 - y0) * math.sin(th0)
    lateral = -(x1 - x0) * math.sin(th0) + (y1 - y0) * math.cos(th0)
    assert 0.5 * V <= along <= 1.2 * V + 0.02, \
        f'{V} m/s for 1 s moved {along:.3f} m along the heading (odom in metres, +x ahead?)'
    assert abs(lateral) <= 0.02 + 0.05 * along, f'moved {lateral:.3f} m sideways'
    assert odom1.twist.twist.linear.x == pytest.approx(V, abs=0.3 * V), \
        'odom twist.linear.x does not report the forward speed (base frame, m/s)'
    front1 = sector_min(scan1, 0.0, 0.02)
    if math.isfinite(front0) and math.isfinite(front1):
        assert front0 - front1 == pytest.approx(along, abs=0.05 + 0.15 * along), \
            f'driving {along:.3f} m forward shortened the range straight ahead from ' \
            f'{front0:.3f} to {front1:.3f} m: scan and odometry disagree'


def test_positive_angular_command_turns_counter_clockwise_and_the_scan_turns_with_it(sim):
    _start(sim)
    sim.drive(lambda s: (0.0, 0.0), 0.3)
    scan0, odom0 = sim.latest_pair()
    x0, y0, th0 = pose_of(odom0)
    sim.drive(lambda s: (0.0, W), 1.0)
    sim.drive(lambda s: (0.0, 0.0), 0.5)           # let any velocity lag settle
    scan1, odom1 = sim.latest_pair()
    x1, y1, th1 = pose_of(odom1)
    turned = wrap(th1 - th0)
    assert 0.5 * W <= turned <= 1.3 * W + 0.05, \
        f'{W} rad/s for 1 s turned the odometry yaw by {turned:.3f} rad (REP-103: ' \
        'positive angular.z is counter-clockwise)'
    assert math.hypot(x1 - x0, y1 - y0) < 0.05, 'turning on the spot moved the robot'
    inc = scan0.angle_increment
    expected = turned / inc
    shift, err = rotation_shift(scan0, scan1, int(1.5 * abs(expected)) + 5)
    assert abs(shift - expected) <= 2 + 0.05 * abs(expected) and err < 0.15, \
        f'after turning {turned:.3f} rad the scan moved by {shift} beams (expected ' \
        f'{expected:.1f}, median mismatch {err:.3f} m): ranges must be in the laser frame, ' \
        'counter-clockwise from angle_min'


def test_commands_that_stop_arriving_stop_the_robot(sim):
    """The watchdog: a robot whose commands stop must stop within 1 s of sim time."""
    _start(sim)
    _face_free_space(sim)
    sim.drive(lambda s: (V, 0.0), 0.5)
    last_command = sim.now_ns()
    try:
        wait_for(lambda: sim.now_ns() >= last_command + 1_300_000_000, 12.0)
    except AssertionError:
        moved = sim.now_ns() - last_command
        assert moved <= 0, (f'without commands the simulator advanced only {moved * 1e-9:.2f}'
                            ' s in 12 s: it should either wait (lockstep) or keep time')
        return          # a lockstep simulator that waits for commands cannot drive off
    odoms = sim.since(sim.odoms, last_command + 1_000_000_000)
    assert len(odoms) >= 2
    (xa, ya, _), (xb, yb, _) = pose_of(odoms[0]), pose_of(odoms[-1])
    assert math.hypot(xb - xa, yb - ya) < 0.005, \
        'the robot kept moving more than 1 s after the last command (no watchdog)'


def test_non_finite_commands_stop_the_robot_and_are_survived(sim, simulator):
    _start(sim)
    _face_free_space(sim)
    sim.drive(lambda s: (V, 0.0), 0.4)
    sim.drive(lambda s: (math.nan, 0.0), 0.5)
    t = sim.drive(lambda s: (math.inf, math.nan), 0.5)
    odoms = sim.since(sim.odoms, t)
    assert all(finite(*pose_of(o)) for o in odoms), 'NaN commands made the odometry NaN'
    (xa, ya, _), (xb, yb, _) = pose_of(odoms[0]), pose_of(odoms[-1])
    assert math.hypot(xb - xa, yb - ya) < 0.01, \
        'the robot kept moving under NaN/inf commands (they must stop it)'
    assert simulator.running()
    _, odom0 = sim.latest_pair()
    sim.drive(lambda s: (0.0, W), 0.5)             # and valid commands work again
    _, odom1 = sim.latest_pair()
    assert wrap(pose_of(odom1)[2] - pose_of(odom0)[2]) > 0.2


def _facing_a_wall(scan):
    """A flat surface 0.6-2.5 m straight ahead, square to the heading, filling +-0.4 rad,
    and nothing within 0.5 m beside the path: driving at it cannot slide off anything."""
    fit = flat_surface_ahead(scan, 0.4)
    return (fit is not None and 0.6 <= fit[0] <= 2.5 and abs(fit[1]) < 0.03
            and fit[2] < 0.02 and sector_min(scan, 0.0, 1.2) > 0.5)


def test_the_robot_cannot_drive_through_a_wall(sim, simulator, client):
    _start(sim)
    if not sim.turn_until(_facing_a_wall, 0.3, sim_seconds=25.0):
        message = ('turning through a full circle found no flat wall 0.6-2.5 m away to '
                   'drive into')
        if simulator.name == 'custom':
            pytest.skip(message + ': collision behaviour not checked in this world')
        pytest.fail(message)
    sim.drive(lambda s: (0.0, 0.0), 0.3)            # let a turning lag settle
    scan0, odom0 = sim.latest_pair()
    x0, y0, th0 = pose_of(odom0)
    wall = flat_surface_ahead(scan0, 0.4)[0]
    t = sim.drive(lambda s: (V, 0.0), wall / V + 2.0)
    odoms = sim.since(sim.odoms, t)
    travel = [(pose_of(o)[0] - x0) * math.cos(th0) + (pose_of(o)[1] - y0) * math.sin(th0)
              for o in odoms]
    assert max(travel) <= wall + 0.03, \
        f'the robot went {max(travel):.3f} m toward a wall {wall:.3f} m ahead: it passed ' \
        'through'
    assert max(travel) >= 0.5 * (wall - 0.5), \
        f'the robot stopped after {max(travel):.3f} m with a wall {wall:.3f} m ahead'
    assert travel[-1] - travel[-4] < 0.005, 'the robot did not stop at the wall'
    final = sim.latest_scan()
    assert sector_min(final, 0.0, 0.4) < wall - max(travel) + 0.05, \
        'pressed against the wall, the scan does not show it close ahead'
    if client.offers('contact'):
        contacts = sim.since(sim.contacts, t)
        assert any(c.in_contact for c in contacts), \
            'pushed against a wall, the contact topic never reported in_contact'


# ---- optional: reset -------------------------------------------------------------------
def test_reset_starts_the_episode_it_reports(sim, simulator, client):
    needs(simulator, client, 'reset')
    assert client.info['reset'] == [TYPES['reset']], client.info['reset']
    sim.drive(lambda s: (0.0, W), 0.3)
    res = sim.reset(use_seed=True, seed=SEED)
    assert res.success, res.message
    start, goal = res.start_pose.pose, res.goal_pose.pose
    assert finite(start.position.x, start.position.y, goal.position.x, goal.position.y)
    odom = sim.odom_at(stamp_ns(res.stamp))
    x, y, th = pose_of(odom)
    assert math.hypot(x - start.position.x, y - start.position.y) < 0.05, \
        'the first odometry of the episode (stamped with the reset stamp) is not at ' \
        'start_pose'
    assert abs(wrap(th - math.atan2(2 * start.orientation.w * start.orientation.z,
                                    1 - 2 * start.orientation.z ** 2))) < 0.05
    assert any(stamp_ns(s.header.stamp) == stamp_ns(res.stamp) for s in sim.scans[-20:]), \
        'no scan carries the reset stamp (the first observation of the episode)'
    if client.offers('contact'):
        # the reset's stamp may also be that of the previous episode's last step: the
        # newest message with it is the episode's first
        sim.drive(lambda s: (0.0, 0.0), 0.2)
        t = stamp_ns(res.stamp)
        first = [c for c in sim.since(sim.contacts, t) if stamp_ns(c.header.stamp) == t]
        later = [c for c in sim.since(sim.contacts, t + 1)]
        assert first and later, 'no contact messages for the new episode'
        assert not first[-1].in_contact and not any(c.in_contact for c in later), \
            'a fresh episode starts in contact'


def test_reset_is_deterministic_per_seed_and_refuses_bad_requests(sim, simulator, client):
    needs(simulator, client, 'reset')
    a, b, c = (sim.reset(use_seed=True, seed=s) for s in (SEED, SEED, SEED + 1))
    assert a.success and b.success and c.success
    pa, pb, pc = ((r.start_pose.pose.position, r.goal_pose.pose.position) for r in (a, b, c))
    assert (pa[0].x, pa[0].y, pa[1].x, pa[1].y) == (pb[0].x, pb[0].y, pb[1].x, pb[1].y), \
        'the same seed gave different episodes: evaluation seeds would not be repeatable'
    assert (pa[0].x, pa[1].x) != (pc[0].x, pc[1].x), 'different seeds gave the same episode'
    assert b.episode_id != a.episode_id
    bad = sim.reset(world='no_such_world_rl_nav_conformance')
    assert not bad.success and bad.message, 'an unknown world must be refused with a reason'
    inside = sim.reset(use_seed=True, seed=SEED, use_start=True,
                       start=Pose2D(x=math.nan, y=0.0, theta=0.0))
    assert not inside.success and inside.message, 'a NaN start must be refused with a reason'
    again = sim.reset(use_seed=True, seed=SEED)
    assert again.success, f'refusals must leave the simulator usable: {again.message}'


# ---- optional: goal_pose, contact, clock ---------------------------------------------------
def test_goal_pose_is_latched_and_matches_the_reset(sim, simulator, client):
    needs(simulator, client, 'goal_pose')
    info = client.info['goal_pose']
    assert info.topic_type == TYPES['goal_pose']
    assert info.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL and \
        info.qos_profile.reliability == ReliabilityPolicy.RELIABLE, \
        'goal_pose must be reliable + transient local, so a late subscriber gets it'
    res = sim.reset(use_seed=True, seed=SEED) if client.offers('reset') else None
    sub, store = sim.latched_goal_subscription()
    try:
        wait_for(lambda: store, 10.0, message='the latched goal_pose for a late subscriber')
        goal = store[-1]
        assert goal.header.frame_id, 'goal_pose has no frame_id'
        assert finite(goal.pose.position.x, goal.pose.position.y)
        if res is not None:
            assert (goal.pose.position.x, goal.pose.position.y) == pytest.approx(
                (res.goal_pose.pose.position.x, res.goal_pose.pose.position.y), abs=1e-6)
            assert goal.header.frame_id == sim.odoms[-1].header.frame_id, \
                'goal_pose must be in the odometry frame'
    finally:
        sim.node.destroy_subscription(sub)


def test_contact_messages_pair_with_scans(sim, simulator, client):
    needs(simulator, client, 'contact')
    assert client.info['contact'].topic_type == TYPES['contact']
    start = sim.drive(lambda s: (0.0, W), 1.0)
    sim.odom_at(sim.now_ns())
    contacts = {stamp_ns(c.header.stamp) for c in sim.since(sim.contacts, start)}
    scans = [stamp_ns(s.header.stamp) for s in sim.since(sim.scans, start)][:-2]
    missing = [s for s in scans if s not in contacts]
    assert not missing, f'{len(missing)} of {len(scans)} steps have no contact message ' \
        'with the scan\'s stamp (the agent waits for it)'


def test_clock_drives_the_stamps(sim, simulator, client):
    needs(simulator, client, 'clock')
    start = sim.drive(lambda s: (0.0, 0.0), 1.0)
    clocks = [stamp_ns(c.clock) for c in list(sim.clocks)]
    assert clocks, 'no /clock message while stepping'
    assert all(b >= a for a, b in zip(clocks, clocks[1:])), '/clock went backwards'
    scans = [stamp_ns(s.header.stamp) for s in sim.since(sim.scans, start)]
    recent = [c for c in clocks if c >= start - 1_000_000_000]
    assert recent and min(recent) - 500_000_000 <= scans[0] and \
        scans[-1] <= max(clocks) + 500_000_000, \
        f'scan stamps {scans[0] * 1e-9:.2f}-{scans[-1] * 1e-9:.2f} s are not on /clock ' \
        f'({min(clocks) * 1e-9:.2f}-{max(clocks) * 1e-9:.2f} s): stamp from the sim clock'


# ---- last: shutting down ---------------------------------------------------------------
def test_stops_cleanly_on_sigint(simulator, client):
    code = simulator.interrupt(timeout=10.0)
    assert code is not None, 'the simulator ignored SIGINT for 10 s'
    assert code in (0, -2, 130), f'exit code {code} on SIGINT:\n{simulator.output()}'
