"""The agent's pure step matching (core/step_sync.py) and episode session (core/session.py)."""

import math

import numpy as np
import pytest

from rl_nav_agent.core import outcomes
from rl_nav_agent.core.observation import ObservationConfig
from rl_nav_agent.core.session import (EpisodeSchedule, Phase, RobotSession, Step,
                                       ended_without_reset, without_reset)
from rl_nav_agent.core.step_sync import LatestSync, StampSync, make_sync
from rl_nav_agent.core.task import TaskConfig

MS = 1_000_000


# ---- step matching --------------------------------------------------------------------
def test_stamp_sync_completes_on_one_stamp_and_waits_for_contact():
    contact = [False]
    sync = StampSync(lambda: contact[0])
    assert sync.add('scan', 100, 's1') is None
    assert sync.add('odom', 200, 'o2') is None             # another stamp: no step
    assert sync.add('odom', 100, 'o1') == {'scan': 's1', 'odom': 'o1'}
    assert list(sync.pending) == [200]                      # older partials went with it
    contact[0] = True
    sync.add('scan', 300, 's3')
    assert sync.add('odom', 300, 'o3') is None              # contact expected now
    assert sync.add('contact', 300, 'c3') == {'scan': 's3', 'odom': 'o3', 'contact': 'c3'}


def test_stamp_sync_prunes_partial_steps_and_clears_on_reset():
    sync = StampSync(lambda: False)
    for t in range(25):
        sync.add('scan', t, t)                               # odometry lost
    assert len(sync.pending) <= 20 and max(sync.pending) == 24
    sync.on_reset()
    assert sync.pending == {}


def test_latest_sync_pairs_each_scan_with_the_first_usable_odometry():
    sync = LatestSync(lambda: False, max_age_ns=10 * MS)
    assert sync.add('odom', 97 * MS, 'old') is None
    # odometry older than the scan that arrived before it does not complete it ...
    assert sync.add('scan', 100 * MS, 's1') is None
    # ... one arriving after it does, even if stamped a little earlier (within max_age)
    assert sync.add('odom', 98 * MS, 'o1') == {'scan': 's1', 'odom': 'o1'}
    assert sync.add('odom', 99 * MS, 'o1b') is None          # the scan's step is made
    # too far from the scan: no step; the next scan counts the skipped one
    assert sync.add('scan', 200 * MS, 's2') is None
    assert sync.add('odom', 250 * MS, 'far') is None
    assert sync.skipped == 0
    assert sync.add('scan', 300 * MS, 's3') is None
    assert sync.skipped == 1
    assert sync.add('odom', 301 * MS, 'o3') == {'scan': 's3', 'odom': 'o3'}


def test_latest_sync_drops_a_scan_waiting_across_a_reset():
    sync = LatestSync(lambda: False, max_age_ns=10 * MS)
    sync.add('scan', 100 * MS, 's1')
    sync.drop_scan_before(50 * MS)                           # stamped after: kept
    assert sync.add('odom', 100 * MS, 'o') == {'scan': 's1', 'odom': 'o'}
    sync.add('scan', 200 * MS, 's2')
    sync.drop_scan_before(300 * MS)                          # stepped before the reset
    assert sync.add('odom', 200 * MS, 'o2') is None
    sync.add('scan', 400 * MS, 's4')
    sync.on_reset()
    assert sync.add('odom', 400 * MS, 'o4') is None


def test_stamp_sync_cap_holds_under_a_flood_of_unmatched_messages():
    sync = StampSync(lambda: False, max_pending=8)
    for k in range(10_000):                  # scans whose odometry never comes
        assert sync.add('scan', k, object()) is None
        assert len(sync.pending) <= 8
    assert sync.pruned >= 10_000 - 8
    assert sync.add('odom', 9_999, object()) is not None      # the newest still completes


def test_make_sync_refuses_unknown_modes():
    assert isinstance(make_sync('stamp', lambda: False, 0), StampSync)
    with pytest.raises(ValueError, match='sometimes'):
        make_sync('sometimes', lambda: False, 0)


# ---- the episode session --------------------------------------------------------------
def free_scan(n=36):
    return {'ranges': [3.0] * n, 'angle_min': -math.pi, 'angle_increment': 2 * math.pi / n,
            'range_min': 0.1, 'range_max': 3.5}


def session(**task):
    return RobotSession('robot_0', ObservationConfig(), TaskConfig(**task))


def step(t_s, x, y=0.0, contact=False):
    return Step(int(t_s * 1e9), (x, y, 0.0), free_scan(), contact)


def test_a_reset_episode_runs_to_the_goal():
    r = session()
    assert r.phase is Phase.IDLE and r.ns == 'robot_0/'
    r.begin_reset(now=10.0)
    assert r.phase is Phase.RESETTING and r.reset_overdue(16.0, 5.0)
    r.early = 'an early step'
    early = r.reset_done(7, (2.0, 0.0), (0.0, 0.0), seed=42, stamp_ns=int(1e9),
                         keep_goal=False)
    assert early == 'an early step' and r.phase is Phase.RUNNING and r.goal == (2.0, 0.0)
    first = r.observe(step(1.0, 0.0))
    assert first.obs is not None and first.transition is None and first.distance == 2.0
    r.act(first.obs, first.distance, np.array([1.0, 0.0]), -1.0, version=3)
    second = r.observe(step(1.1, 1.0))
    assert second.transition is not None and second.outcome is None
    assert second.transition.policy_version == 3 and second.transition.reward > 0.9
    r.act(second.obs, second.distance, np.array([1.0, 0.0]), -1.0, version=3)
    third = r.observe(step(1.2, 1.9))                      # within the goal tolerance
    assert third.obs is None and third.outcome == outcomes.GOAL
    assert third.transition.terminated
    summary, record = r.finish(third.outcome, int(1.2e9), 3, has_reset=True)
    assert r.phase is Phase.IDLE and summary.steps == 2 and summary.episode_id == 7
    assert record.seed == 42 and len(record.poses) == 3 and r.goal_fresh is False


def test_steps_that_are_not_the_episodes_are_skipped():
    r = session()
    r.begin_reset(0.0)
    r.reset_done(1, (3.0, 0.0), (0.0, 0.0), 1, int(5e9), keep_goal=False)
    assert r.observe(step(4.9, 0.0)) is None               # stamped before the reset
    assert r.observe(step(5.0, 1.0)) is None               # the previous episode's pose
    assert r.observe(step(5.0, 0.0)).obs is not None


def test_time_going_back_aborts_the_episode():
    r = session()
    r.begin_reset(0.0)
    r.reset_done(1, (3.0, 0.0), (0.0, 0.0), 1, int(5e9), keep_goal=False)
    seen = r.observe(step(5.0, 0.0))
    r.act(seen.obs, seen.distance, np.zeros(2), -1.0, 1)
    back = r.observe(step(0.1, 0.0))                       # the simulator restarted
    assert back.restarted and back.outcome == outcomes.ABORTED and back.obs is None


def test_without_reset_a_timeout_keeps_the_goal_and_a_collision_ends_it():
    r = session(max_steps=1)
    assert not r.start_here()                              # no goal yet
    r.set_goal((5.0, 0.0))
    assert r.start_here() and r.phase is Phase.RUNNING
    seen = r.observe(step(0.0, 0.0))
    r.act(seen.obs, seen.distance, np.zeros(2), -1.0, 1)
    out = r.observe(step(0.1, 0.0))
    assert out.outcome == outcomes.TIMEOUT and out.transition.truncated
    r.finish(out.outcome, int(0.1e9), 1, has_reset=False)
    assert r.goal_fresh and r.start_here()                 # the next episode goes on
    seen = r.observe(step(0.2, 0.0))
    r.act(seen.obs, seen.distance, np.zeros(2), -1.0, 1)
    out = r.observe(step(0.3, 0.0, contact=True))
    assert out.outcome == outcomes.COLLISION
    r.finish(out.outcome, int(0.3e9), 1, has_reset=False)
    assert not r.goal_fresh and not r.start_here()         # waits for a new goal


def test_a_goal_from_the_topic_updates_the_running_episode_and_can_be_kept():
    r = session()
    r.set_goal((1.0, 1.0))
    r.begin_reset(0.0)
    r.reset_done(1, (4.0, 4.0), (0.0, 0.0), 1, 0, keep_goal=True)
    assert r.goal == (1.0, 1.0)
    r.set_goal((2.0, 2.0))
    assert r.episode.goal == (2.0, 2.0)


def test_episode_schedule_seeds_limits_and_cancel():
    given = EpisodeSchedule([5, 6], 0, np.random.default_rng(0), 1_000_000)
    assert [given.next_seed(), given.next_seed()] == [5, 6]
    given.cancel()                                          # the reset for 6 failed
    assert [given.next_seed(), given.next_seed()] == [6, None] and given.started == 2
    drawn = EpisodeSchedule([], 3, np.random.default_rng(0), 1_000_000)
    seeds = [drawn.next_seed() for _ in range(4)]
    assert seeds[3] is None and all(0 <= s < 1_000_000 for s in seeds[:3])
    assert drawn.exhausted() and not drawn.start_unseeded()


def test_without_a_reset_service_a_fresh_goal_starts_else_the_goal_source_decides():
    assert without_reset('topic', (1.0, 2.0), True) == 'start'
    assert without_reset('parameter', (1.0, 2.0), True) == 'start'
    assert without_reset('parameter', (1.0, 2.0), False) == 'done'
    assert without_reset('action', None, False) == 'action'
    assert without_reset('topic', (1.0, 2.0), False) == 'wait'
    assert without_reset('auto', None, True) == 'wait'


def test_the_line_of_an_episode_ended_without_a_reset_service():
    assert ended_without_reset(outcomes.GOAL, 42, 'parameter') == \
        'goal reached after 42 steps; no reset service: done (goal_source parameter)'
    assert ended_without_reset(outcomes.COLLISION, 7, 'topic') == \
        'collision after 7 steps; no reset service: robot stopped, waiting for a new goal'
    assert ended_without_reset(outcomes.ABORTED, 3, 'topic').startswith('episode aborted')
    assert ended_without_reset(outcomes.TIMEOUT, 400, 'topic') is None


def test_the_command_evades_what_the_sessions_scans_show_coming():
    # agent_node's path: the session's command for the policy's action, full speed ahead,
    # with a disc coming head on at 0.5 m/s over three steps 0.1 s apart
    from test_motion import scan_of
    walls = [((-6, -6), (6, -6)), ((6, -6), (6, 6)), ((6, 6), (-6, 6)), ((-6, 6), (-6, -6))]
    commands = {}
    for horizon in (0.0, 2.5):
        r = session(evasion_horizon=horizon)
        r.begin_reset(0.0)
        r.reset_done(1, (5.0, 0.0), (0.0, 0.0), 1, 0, keep_goal=False)
        for k in range(3):
            scan = scan_of((0, 0, 0), walls, discs=[((1.7 - 0.05 * k, 0.0), 0.2)])
            seen = r.observe(Step(k * 100 * MS, (0.0, 0.0, 0.0), scan, False))
            r.act(seen.obs, seen.distance, np.array([1.0, 0.0]), -1.0, 1)
        commands[horizon] = r.command(np.array([1.0, 0.0]), None)
    assert commands[0.0] == (0.5, 0.0)                      # off: the action's command
    assert commands[2.5] != (0.5, 0.0) and abs(commands[2.5][1]) > 0.1   # on: it turns away


def test_the_command_turns_in_place_towards_a_plan_behind_the_robot():
    # agent_node's path: a plan (core/plan.py's follower, as the agent's /plan subscription
    # fills it) that leads back behind the robot; with rotate_to_plan the session's command
    # for a full-speed action is a turn in place towards it, without the action's command
    from rl_nav_agent.core.plan import PlanFollower
    commands = {}
    for angle in (0.0, 1.57):
        r = session(rotate_to_plan=angle)
        r.follower = PlanFollower(1.5, 0)
        r.begin_reset(0.0)
        r.reset_done(1, (5.0, 0.0), (0.0, 0.0), 1, 0, keep_goal=False)
        r.follower.take([(0.0, 0.0), (-2.0, 0.0), (-2.0, 3.0), (5.0, 0.0)], 0)
        seen = r.observe(step(0.0, 0.0))
        r.act(seen.obs, seen.distance, np.array([1.0, 0.0]), -1.0, 1)
        commands[angle] = r.command(np.array([1.0, 0.0]), None)
    assert commands[0.0] == (0.5, 0.0)                      # off: the action's command
    assert commands[1.57][0] == 0.0 and abs(commands[1.57][1]) == 2.0   # on: turning in place
