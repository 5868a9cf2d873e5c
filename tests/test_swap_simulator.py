"""The agent and trainer, unchanged, against the second simulator (kinematic_sim: no
physics engine, a 270-degree lidar, no contact topic), and the agent's behaviour when the
simulator offers no reset service (docs/CONTRACT.md, "Optional parts")."""

import math
import pathlib
import sys

import pytest
from geometry_msgs.msg import Point, Pose2D
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from rosharness import RosProcess, wait_for
from simclient import RELIABLE, SimClient, stamp_ns
from test_agent_nodes import Listener, trainer

from rl_nav_agent.core.observation import ObservationConfig
from rl_nav_msgs.msg import EpisodeResult

pytestmark = pytest.mark.ros
ROOT = pathlib.Path(__file__).resolve().parents[1]


def test_agent_and_trainer_train_in_the_kinematic_simulator_unchanged(ros_probe, tmp_path):
    listen = Listener(ros_probe)
    sim = RosProcess('rl_nav_sim', 'kinematic_sim')      # random_obstacles, no contact topic
    train = trainer(tmp_path / 'run')
    agent = RosProcess('rl_nav_agent', 'agent_node', ros_args=['-p', 'max_steps:=100'])
    procs = [sim, train, agent]
    try:
        wait_for(lambda: listen.version_seen() >= 2 and len(listen.results) >= 5, 120.0,
                 message='transitions from policy v2+ and five finished episodes')
        outcomes = {r.outcome for r in listen.results}
        # collisions can only come from the scan here: nothing publishes contact
        assert EpisodeResult.OUTCOME_COLLISION in outcomes, outcomes
        assert ros_probe.node.count_publishers('/contact') == 0
        t = listen.transitions[-1]
        # 216 beams over 270 deg -> 20 sectors (and their 20 passages)
        assert len(t.observation) == ObservationConfig().dim == 45
        # (sectors a narrower lidar cannot see read free: test_observation_task.py)
    finally:
        codes = [p.stop() for p in reversed(procs)]
    assert codes == [0, 0, 0], [p.output()[-2000:] for p in procs]


def _placed_kinematic_sim(ros_probe, start=(2.0, 2.0, 0.0)):
    """kinematic_sim in the empty room with the robot put at start (by the test, once)."""
    sim = RosProcess('rl_nav_sim', 'kinematic_sim', ros_args=['-p', 'world:=empty_room'])
    client = SimClient(ros_probe)
    client.wait_ready()
    res = client.reset(use_start=True, start=Pose2D(x=start[0], y=start[1], theta=start[2]),
                       use_goal=True)
    assert res.success, res.message
    return sim, client


def test_without_reset_episodes_are_truncated_and_go_on_from_where_the_robot_is(
        ros_probe, tmp_path):
    sim, client = _placed_kinematic_sim(ros_probe)
    listen = Listener(ros_probe)
    odoms = []
    ros_probe.node.create_subscription(Odometry, 'odom', odoms.append, RELIABLE)
    goal = (6.0, 6.0)
    agent = RosProcess('rl_nav_agent', 'agent_node', ros_args=[
        '-p', 'use_reset:=false', '-p', 'goal_source:=parameter',
        '-p', f'fixed_goal:=[{goal[0]}, {goal[1]}]', '-p', 'mode:=evaluate',
        '-p', 'max_steps:=20', '-p', 'max_linear_velocity:=0.2'])
    try:
        wait_for(lambda: len(listen.results) >= 3, 60.0, message='three episodes')
        # DDS discovery can take a few seconds: the first results may have gone before
        # our subscription matched, so the ids need not start at 0 (but must follow on)
        results = list(listen.results)[:3]
        first_id = results[0].episode_id
        assert [r.episode_id for r in results] == [first_id, first_id + 1, first_id + 2]
        if first_id == 0:       # the first episode starts where the test put the robot
            assert results[0].start_goal_distance == pytest.approx(math.hypot(4.0, 4.0),
                                                                   abs=0.05)
        checked = 0
        by_stamp = {stamp_ns(o.header.stamp): o for o in list(odoms)}
        for prev, nxt in zip(results, results[1:]):
            if prev.outcome != EpisodeResult.OUTCOME_TIMEOUT:
                break
            assert prev.steps == 20
            # the next episode starts where the last one ended (one stop command later);
            # on a loaded machine the probe may have dropped that odometry message
            end = by_stamp.get(stamp_ns(prev.header.stamp))
            if end is None:
                continue
            d = math.hypot(goal[0] - end.pose.pose.position.x,
                           goal[1] - end.pose.pose.position.y)
            assert nxt.start_goal_distance == pytest.approx(d, abs=0.05)
            checked += 1
        assert checked or results[0].outcome != EpisodeResult.OUTCOME_TIMEOUT, \
            'no episode end to compare with the next start'
        steps = sorted(by_stamp.items())
        for (ta, a), (tb, b) in zip(steps, steps[1:]):
            gap = max(1, round((tb - ta) / 100_000_000))       # 0.1 s steps between them
            jump = math.hypot(b.pose.pose.position.x - a.pose.pose.position.x,
                              b.pose.pose.position.y - a.pose.pose.position.y)
            assert jump < 0.05 * gap, 'the robot jumped: something reset the simulator'
    finally:
        codes = [agent.stop(), sim.stop()]
    assert codes == [0, 0]


def test_a_fixed_goal_reached_ends_the_run(ros_probe):
    """goal_source:=parameter without reset: drive to fixed_goal, stop, exit."""
    sim, client = _placed_kinematic_sim(ros_probe)
    listen = Listener(ros_probe)
    agent = RosProcess('rl_nav_agent', 'agent_node', ros_args=[
        '-p', 'use_reset:=false', '-p', 'goal_source:=parameter',
        '-p', 'fixed_goal:=[2.1, 2.0]', '-p', 'mode:=evaluate'])
    try:
        assert agent.wait(timeout=60) == 0, agent.output()
        out = agent.output()
        assert 'goal reached after' in out and 'done (goal_source parameter)' in out, out
        assert '1 episode(s) finished' in out
        # the result reaches a subscriber the agent has matched before it exits (on a
        # loaded machine discovery can take longer than the episode: then it saw none)
        assert [r.outcome for r in listen.results] in (
            [], [EpisodeResult.OUTCOME_GOAL_REACHED])
    finally:
        agent.stop()
        sim.stop()


def test_goal_from_the_topic_without_reset_and_bad_goal_parameters(ros_probe):
    sim, client = _placed_kinematic_sim(ros_probe)
    listen = Listener(ros_probe)
    odoms = []
    ros_probe.node.create_subscription(Odometry, 'odom', odoms.append, RELIABLE)
    # no reset service: the goal comes from the simulator's latched goal_pose
    res = client.reset(use_start=True, start=Pose2D(x=2.0, y=2.0, theta=0.0), use_goal=True,
                       goal=Point(x=5.0, y=2.0))
    assert res.success
    # slow, so that the robot, driving on from episode to episode without a reset, stays
    # clear of the walls for as long as the test looks (at 0.5 m/s it reached one within
    # a few 1 s episodes, and every episode after started in contact: a 1-step collision)
    agent = RosProcess('rl_nav_agent', 'agent_node', ros_args=[
        '-p', 'use_reset:=false', '-p', 'mode:=evaluate', '-p', 'max_steps:=10',
        '-p', 'max_linear_velocity:=0.05'])
    try:
        try:
            wait_for(lambda: listen.results, 60.0, message='an episode')
        except AssertionError as exc:
            raise AssertionError(f'{exc}\nagent:\n{agent.output()[-3000:]}\nsim:\n'
                                 f'{sim.output()[-2000:]}') from None
        wait_for(lambda: len(listen.results) >= 2, 30.0, message='two episodes')

        def start_of(r):     # an episode without reset starts at its first step
            return stamp_ns(r.header.stamp) - (r.sim_duration.sec * 1_000_000_000
                                               + r.sim_duration.nanosec)

        # the odometry comes on another topic from another process: its subscription may
        # match later than the results', and its messages arrive on their own (a lockstep
        # simulator steps hundreds a second); the episodes go on, so wait for one whose
        # start this probe has seen
        wait_for(lambda: {start_of(r) for r in list(listen.results)} & {
            stamp_ns(o.header.stamp) for o in list(odoms)}, 30.0,
            message="an episode start's odometry")
        results = list(listen.results)      # the first may have gone before we matched
        by_stamp = {stamp_ns(o.header.stamp): o for o in list(odoms)}
        checked = 0
        for r in results:
            assert r.steps == 10 and r.outcome == EpisodeResult.OUTCOME_TIMEOUT
            start = start_of(r)
            assert r.sim_duration.sec * 10 + r.sim_duration.nanosec // 100_000_000 == 10
            o = by_stamp.get(start)
            if o is not None:
                d = math.hypot(5.0 - o.pose.pose.position.x, 2.0 - o.pose.pose.position.y)
                assert r.start_goal_distance == pytest.approx(d, abs=1e-3)
                checked += 1
        assert checked, 'no episode start found among the recorded odometry'
        if listen.results[0].episode_id == 0:
            assert listen.results[0].start_goal_distance == pytest.approx(3.0, abs=0.05)
    finally:
        codes = [agent.stop(), sim.stop()]
    assert codes == [0, 0]
    for args, name in ((['-p', 'goal_source:=parameter', '-p', 'fixed_goal:=[1.0]'],
                        'fixed_goal'),
                       (['-p', 'sync:=sometimes'], 'sync'),
                       (['-p', 'max_odom_age:=-1.0'], 'max_odom_age')):
        bad = RosProcess('rl_nav_agent', 'agent_node', ros_args=args)
        assert bad.wait(timeout=30) == 2 and f'parameter {name}' in bad.output(), \
            bad.output()


def test_sync_latest_pairs_scans_with_odometry_of_other_stamps(ros_probe):
    """A driver stamping odometry 3 ms before its scans: no step matches with the default
    sync:=stamp, every scan makes one with sync:=latest."""
    sim = RosProcess('broken_sim', 'broken_sim', program=[
        sys.executable, str(ROOT / 'tests' / 'conformance' / 'broken_sim.py'), 'odom_offset'],
        ros_args=['-p', 'world:=empty_room', '-p', 'lockstep_timeout:=0.05'])
    listen = Listener(ros_probe)
    clock = []
    ros_probe.node.create_subscription(Clock, '/clock', clock.append, RELIABLE)
    agents = []
    try:
        strict = RosProcess('rl_nav_agent', 'agent_node', ros_args=[
            '-p', 'max_steps:=10', '-p', 'mode:=evaluate'])
        agents.append(strict)
        wait_for(lambda: 'policy version' in strict.output(), 30.0, message='the agent')
        t0 = stamp_ns(wait_for(lambda: clock, 30.0, message='/clock')[-1].clock)
        wait_for(lambda: stamp_ns(clock[-1].clock) > t0 + 3_000_000_000, 60.0,
                 message='3 s of simulator time')       # time for 3 episodes of 10 steps
        assert listen.results == [], 'steps matched although no stamps are equal'
        assert strict.stop() == 0
        latest = RosProcess('rl_nav_agent', 'agent_node', ros_args=[
            '-p', 'sync:=latest', '-p', 'max_steps:=10', '-p', 'mode:=evaluate'])
        agents.append(latest)
        wait_for(lambda: len(listen.results) >= 2, 60.0,
                 message='episodes of the sync:=latest agent')
        assert all(r.steps > 0 for r in listen.results), \
            [(r.outcome, r.steps, r.episode_id) for r in listen.results]
    finally:
        codes = [a.stop() for a in agents] + [sim.stop()]
    assert codes == [0] * len(codes)


@pytest.mark.parametrize('args, reason', [
    (['-p', 'world:=no_such_world'], 'no_such_world'),
    (['-p', 'lidar_beams:=1'], 'lidar_beams'),
    (['-p', 'max_move:=0.5'], 'max_move'),
])
def test_kinematic_sim_refuses_bad_parameters_with_the_reason(args, reason):
    proc = RosProcess('rl_nav_sim', 'kinematic_sim', ros_args=args)
    assert proc.wait(timeout=30) == 2, proc.output()
    assert reason in proc.output()
