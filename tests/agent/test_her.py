"""HER for navigation: relabelling toward achieved positions, observations and rewards
recomputed, collisions kept terminal, the future strategy, the check against the agent's own
computation, and the learner storing k relabelled copies per transition."""

import dataclasses
import math

import numpy as np
import pytest

from rl_nav_agent.core.her import HerStep, HindsightRelabeller, agrees, configs, relabel
from rl_nav_agent.core.observation import ObservationConfig, build_observation, goal_features
from rl_nav_agent.core.task import TaskConfig, parse_reward_layout
from rl_nav_agent.training.learner import HER_K, LearnerConfig, make_learner
from rl_nav_tools.learning.nav_task import NavTask

OBS = ObservationConfig()
SPARSE = TaskConfig(reward='sparse')


def step_toward(goal, pose, next_pose, task=TaskConfig(), terminated=False, reward=None):
    sectors = np.full(OBS.sectors, 0.8, np.float32)
    passages = np.full(OBS.sectors, 0.9, np.float32)       # the default layout has them
    obs = build_observation(sectors, pose, goal, [0.1, -0.2], OBS, passages=passages)
    nxt = build_observation(sectors, next_pose, goal, [0.3, 0.4], OBS, passages=passages)
    if reward is None:
        d0 = math.dist(pose[:2], goal)
        d1 = math.dist(next_pose[:2], goal)
        reward = (0.0 if d1 <= task.goal_tolerance else -1.0) if task.reward == 'sparse' \
            else d0 - d1 - task.step_cost
    return HerStep(obs, np.array([0.3, 0.4], np.float32), reward, nxt, terminated, pose,
                   next_pose, goal, OBS, task)


def test_relabelling_toward_the_reached_position_recomputes_observation_and_reward():
    for task, reached_reward in ((TaskConfig(), 0.4 - 0.01 + 10.0), (SPARSE, 0.0)):
        step = step_toward((5.0, 5.0), (0.0, 0.0, 0.0), (0.4, 0.0, 0.1), task)
        obs, nxt, reward, terminated = relabel(step, (0.4, 0.0))
        assert terminated and reward == pytest.approx(reached_reward)
        # only the goal part changes: the sectors and the previous action stay
        np.testing.assert_array_equal(obs[:OBS.sectors], step.obs[:OBS.sectors])
        np.testing.assert_array_equal(obs[-2:], step.obs[-2:])
        np.testing.assert_allclose(obs[OBS.sectors:OBS.sectors + 3],
                                   goal_features((0.0, 0.0, 0.0), (0.4, 0.0), OBS), atol=1e-6)
        np.testing.assert_allclose(nxt[OBS.sectors:OBS.sectors + 3],
                                   goal_features((0.4, 0.0, 0.1), (0.4, 0.0), OBS), atol=1e-6)
    # a goal not reached: sparse -1, dense the progress toward it, not terminal
    _, _, reward, terminated = relabel(step, (0.0, 3.0))
    assert reward == -1.0 and not terminated
    _, _, reward, _ = relabel(step_toward((5.0, 5.0), (0.0, 0.0, 0.0), (0.4, 0.0, 0.1)),
                              (3.0, 0.0))
    assert reward == pytest.approx(3.0 - 2.6 - 0.01)


def test_a_collision_stays_terminal_whatever_the_goal():
    crash = step_toward((5.0, 5.0), (0.0, 0.0, 0.0), (0.2, 0.0, 0.0), SPARSE, terminated=True,
                        reward=-1.0 - 10.0)
    for goal in ((3.0, 3.0), (-2.0, 1.0)):
        _, _, reward, terminated = relabel(crash, goal)
        assert terminated and reward == -1.0 - 10.0
    # a goal reached by the very step that also touched something counts as reached, as in
    # the agent's own evaluate_step
    _, _, reward, terminated = relabel(crash, (0.2, 0.0))
    assert terminated and reward == 0.0


def test_future_strategy_relabels_k_times_toward_later_positions_at_the_episode_end():
    her = HindsightRelabeller(3, seed=1)
    goal = (4.0, 0.0)
    poses = [(0.4 * t, 0.0, 0.0) for t in range(6)]     # steps beyond the tolerance
    out = []
    for t in range(5):
        ends = t == 4
        got = her.add('robot_0', 7, step_toward(goal, poses[t], poses[t + 1], SPARSE,
                                                terminated=False), ends)
        assert (len(got) > 0) == ends
        out += got
    assert len(out) == 5 * 3 and her.relabelled == 15 and her.mismatches == 0
    for t in range(5):
        for obs, _, reward, _, terminated in out[3 * t:3 * t + 3]:
            # the goal was one of the positions reached at or after step t
            later = [goal_features(poses[t], p[:2], OBS) for p in poses[t + 1:]]
            assert any(np.allclose(obs[OBS.sectors:OBS.sectors + 3], f, atol=1e-5)
                       for f in later)
            assert terminated == (reward == 0.0)
    # an episode whose end never came is relabelled when the publisher's next one starts
    her.add('robot_0', 8, step_toward(goal, poses[0], poses[1], SPARSE), False)
    assert len(her.add('robot_0', 9, step_toward(goal, poses[0], poses[1], SPARSE),
                       False)) == 3


def test_no_copy_aims_at_a_goal_already_reached_where_the_step_starts():
    """A robot that stands still (or creeps) reaches every later position of its episode at
    once: copies toward those would show states the task never shows (its episode ends at the
    goal), every action rewarded as reaching it. Such drawn goals give no copy, and are
    counted; the rest are relabelled as before."""
    her = HindsightRelabeller(4, seed=2)
    goal = (4.0, 0.0)
    still = [(1.0, 1.0, 0.1 * t) for t in range(11)]           # turning on the spot
    for t in range(10):
        got = her.add('robot_0', 1, step_toward(goal, still[t], still[t + 1]), t == 9)
    assert got == [] and her.relabelled == 0 and her.already_reached == 40
    # a creeping robot, 0.13 m a step: goals within 0.3 m of a step's start give no copy
    creep = [(0.13 * t, 0.0, 0.0) for t in range(21)]
    out = []
    for t in range(20):
        out += her.add('robot_0', 2, step_toward(goal, creep[t], creep[t + 1]), t == 19)
    assert len(out) + her.already_reached - 40 == 20 * 4
    assert 0 < len(out) < 20 * 4 and her.relabelled == len(out)
    for obs, _, reward, _, terminated in out:
        distance = obs[OBS.sectors] * OBS.max_goal_distance
        assert distance > TaskConfig().goal_tolerance
        assert terminated == (reward > 5)           # reached by the step: +10


def test_the_relabeller_checks_itself_against_the_agents_transitions():
    """Transitions the agent's own Episode code produces (NavTask) are recomputed exactly
    for their original goal with the layouts the agent stamps them with; layouts that do not
    describe them (another reward, another sector count) are told."""
    env = NavTask(seed=3, task_cfg=SPARSE)
    env.reset(seed=5)
    rng = np.random.default_rng(0)
    steps = []
    for _ in range(60):
        _, _, term, trunc, _ = env.step(rng.uniform(-1, 1, 2))
        tr = env.transitions[0]
        steps.append(HerStep(tr.observation, tr.action, tr.reward, tr.next_observation,
                             tr.terminated, tr.pose, tr.next_pose, tr.goal,
                             *configs(OBS.layout, SPARSE.reward_layout)))
        if term or trunc:
            env.reset()
    assert all(agrees(s) is None for s in steps)
    why = agrees(dataclasses.replace(steps[0], task=TaskConfig()))    # dense against sparse
    assert 'reward' in why and 'dense:' in why
    assert 'goal features' in agrees(dataclasses.replace(steps[0],
                                                         obs_cfg=ObservationConfig(sectors=12)))
    # the relabeller checks the first and the last step of each episode, not every step
    dense = HindsightRelabeller(2)
    for t, s in enumerate(steps[:10]):
        dense.add('robot_0', 1, dataclasses.replace(s, task=TaskConfig()), t == 9)
    assert dense.mismatches == 2 and 'reward' in dense.first_mismatch


def test_an_off_policy_learner_stores_k_relabelled_copies_per_transition():
    cfg = LearnerConfig(algorithm='sac', hidden=(8,), her=True, n_step=1)
    learner = make_learner(cfg, OBS.dim, 2)
    goal, poses = (6.0, 0.0), [(0.4 * t, 0.0, 0.0) for t in range(11)]
    layouts = (OBS.layout, SPARSE.reward_layout)
    for t in range(10):
        s = step_toward(goal, poses[t], poses[t + 1], SPARSE)
        assert learner.add('robot_0', t, s.obs, s.act, s.reward, s.next_obs, False, t == 9,
                           0, math.nan, (3, s.pose, s.next_pose, s.goal, *layouts))
    assert learner.env_steps == 10 and len(learner.buffer) == 10 + HER_K * 10
    assert learner.her.mismatches == 0 and learner.her.unlabelled == 0
    base = len(learner.buffer)
    # a transition without usable poses is learned from as it is, not relabelled
    s = step_toward(goal, poses[0], poses[1], SPARSE)
    learner.add('robot_1', 0, s.obs, s.act, s.reward, s.next_obs, False, True, 0, math.nan,
                (0, (math.nan, 0.0, 0.0), s.next_pose, s.goal, *layouts))
    assert len(learner.buffer) == base + 1
    # ... and so is one without a reward layout (a bag from before the field), counted
    learner.add('robot_2', 0, s.obs, s.act, s.reward, s.next_obs, False, True, 0, math.nan,
                (0, s.pose, s.next_pose, s.goal, OBS.layout, ''))
    assert len(learner.buffer) == base + 2 and learner.her.unlabelled == 1
    assert learner.her.first_unlabelled == 'no reward_layout'


def test_reward_layouts_round_trip_and_bad_ones_are_refused_with_the_string():
    for task in (TaskConfig(), SPARSE, TaskConfig(goal_tolerance=0.25, step_cost=1e-5,
                                                  progress_weight=-2.0)):
        back = parse_reward_layout(task.reward_layout)
        assert back.reward_layout == task.reward_layout and back.reward == task.reward
        assert back.step_cost == task.step_cost and back.goal_tolerance == task.goal_tolerance
    assert TaskConfig().reward_layout == 'dense:t0.3p1g10c10s0.01'
    for bad in ('', 'dense', 'dense:t0.3p1g10c10', 'dense:tnanp1g10c10s0.01',
                'other:t0.3p1g10c10s0.01', 'dense:txp1g10c10s0.01'):
        with pytest.raises(ValueError, match='not a reward layout'):
            parse_reward_layout(bad)
