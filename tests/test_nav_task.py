"""The core task's progress options (rl_nav_tools/nav_task.py): 'path' measures the reward's
progress along the shortest path on the map, as potential-based shaping; the episode is
otherwise the same."""

import math

import numpy as np
import pytest

from rl_nav_agent.core import outcomes
from rl_nav_agent.core.task import TaskConfig
from rl_nav_common.episodes import EVAL_SEED_BASE
from rl_nav_tools.nav_task import NavTask


def run(progress: str, seed: int, steps: int = 120):
    env = NavTask(seed=0, progress=progress)
    env.reset(seed=seed)
    rng = np.random.default_rng(5)
    rewards, outcome = [], None
    for _ in range(steps):
        _, reward, terminated, truncated, outcome = env.step(
            [rng.uniform(0.2, 1.0), rng.uniform(-0.6, 0.6)])
        rewards.append(reward)
        if terminated or truncated:
            break
    return env, rewards, outcome


@pytest.mark.parametrize('seed,progress', [(1_000_000, 'path'), (1_000_003, 'path'),
                                           (1_000_000, 'shortest')])
def test_path_progress_replaces_the_straight_line_and_telescopes(seed, progress):
    straight, r_straight, out_straight = run('straight', seed)
    path, r_path, out_path = run(progress, seed)
    # the same episode: the reward does not move the robot
    assert straight.poses == path.poses and out_straight == out_path
    assert len(r_straight) == len(r_path) > 10
    field, poses = path.fields[0], path.poses
    goal = field.goal
    potentials = [field.potential(p[:2]) for p in poses]
    assert all(math.isfinite(v) for v in potentials)
    # per step, the straight progress is swapped for the potential's fall; over the
    # episode the difference is the potential's fall less the straight-line distance's
    weight = path.task_cfg.progress_weight
    gap = sum(r_path) - sum(r_straight)
    distances = [math.dist(p[:2], goal) for p in poses]
    expected = weight * ((potentials[0] - potentials[-1]) - (distances[0] - distances[-1]))
    assert gap == pytest.approx(expected, abs=1e-6)
    assert potentials[0] >= distances[0] - 0.15     # no shorter than the straight line


def test_an_unknown_progress_or_one_without_a_progress_term_is_refused():
    with pytest.raises(ValueError, match='progress'):
        NavTask(progress='geodesic')
    with pytest.raises(ValueError, match="'sparse' reward has none"):
        NavTask(progress='path', task_cfg=TaskConfig(reward='sparse'))


def test_the_expert_labels_are_actions_toward_the_goal_and_need_labels_on():
    env = NavTask(seed=0, labels=True)
    env.reset(seed=EVAL_SEED_BASE + 3)
    action = env.expert_action(0)
    assert action.shape == (2,) and np.all(np.abs(action) <= 1.0)
    for _ in range(400):      # the expert's own labels drive it to the goal
        _, _, term, trunc, outcome = env.step(env.expert_action(0))
        if term or trunc:
            break
    assert outcome == outcomes.GOAL
    with pytest.raises(RuntimeError, match='labels=True'):
        NavTask(seed=0).expert_action(0)
