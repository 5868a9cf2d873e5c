"""FetchReach (gymnasium-robotics, MuJoCo) through rl_nav's learners: the goal task's
flattened observation, HER relabelling with the environment's own compute_reward, a few
hundred steps of SAC with HER through core_training.train (the smoke test of issue #32),
and a fixed-seed run that must learn to reach (benchmarks/fetch_reach.py runs the study)."""

import numpy as np
import pytest

from rl_nav_agent.core.policy import Policy
from rl_nav_agent.training.learner import HER_K, LearnerConfig, make_learner
from rl_nav_tools.learning.core_training import train
from rl_nav_common.episodes import eval_seeds
from rl_nav_tools.learning.goal_task import KEYS, GoalTask, critic_probe

ZOO = dict(batch_size=256, gamma=0.95, learning_rate=1e-3, hidden=(64, 64), n_step=1)


@pytest.fixture(scope='module')
def task():
    return GoalTask(seed=0)


def test_the_observation_is_flattened_in_sb3_order_and_held_out_seeds_repeat(task):
    obs = task.reset(seed=1_000_000)
    assert task.obs_dim == len(obs) == 3 + 3 + 10 and task.act_dim == 4
    raw, _ = task.env.reset(seed=1_000_000)
    assert np.allclose(obs, np.concatenate([raw[k] for k in KEYS]))
    assert task.goals.goal == slice(3, 6)           # where HER writes a new goal
    again = GoalTask(seed=5).reset(seed=1_000_000)
    assert np.allclose(obs, again)                 # the same held-out episode
    assert not np.allclose(task.reset()[3:6], obs[3:6])     # a training goal elsewhere


def test_relabelled_copies_aim_at_achieved_goals_with_the_environments_reward(task):
    learner = make_learner(LearnerConfig(her=True, learning_starts=10**6, **ZOO),
                           task.obs_dim, task.act_dim, task.goals)
    policy, rng = Policy(task.obs_dim, task.act_dim, seed=1), np.random.default_rng(0)
    obs, ends, achieved = task.reset(), 0, []
    for step in range(120):                        # two episodes of 50 steps, and 20
        action = policy.step(obs[None], True, 0.1, rng)[0][0]
        nxt, reward, term, trunc, _ = task.step(action)
        achieved.append(task.hindsight_record()[1])
        learner.add('arm', step, obs, action, reward, nxt, term, trunc, 0, 0.0,
                    task.hindsight_record())
        ends += term or trunc
        obs = task.reset() if term or trunc else nxt
    assert ends == 2
    her, buffer = learner.her, learner.buffer
    assert her.relabelled == 100 * HER_K and her.mismatches == 0 and her.unlabelled == 0
    assert buffer.size == 120 + 100 * HER_K
    compute = task.env.unwrapped.compute_reward
    first = np.asarray(achieved[:50])              # what the first episode achieved
    assert np.allclose(buffer.obs[:50, 3:6], buffer.obs[0, 3:6])   # its own goal
    copies = range(50, 50 + 50 * HER_K)            # stored as it ended
    for i in copies:
        goal = buffer.obs[i, 3:6]
        assert np.allclose(buffer.next_obs[i, 3:6], goal)      # both observations
        # a goal a step of the episode achieved, and the reward compute_reward gives it
        assert np.min(np.linalg.norm(first - goal, axis=1)) < 1e-5
        assert float(buffer.rew[i]) == compute(buffer.next_obs[i, :3], goal, {})
    assert any(float(buffer.rew[i]) == 0.0 for i in copies)    # some reach their goal


def test_a_few_hundred_steps_of_sac_with_her_update_and_evaluate(task):
    cfg = LearnerConfig(her=True, learning_starts=100, normalize_observations=True, **ZOO)
    policy, curve = train(cfg, 300, env=GoalTask(seed=1), seed=1, eval_episodes=3,
                          publish_every=50)
    [point] = curve
    assert point['steps'] == 300 and point['updates'] == 201
    assert point['success'] in (0.0, 1 / 3, 2 / 3, 1.0)
    assert policy.version >= 1 and policy.mean is not None     # scaled as it learned


def test_the_critic_probe_sets_the_first_steps_q_against_the_return_that_follows(task):
    """goal_task.critic_probe (the overestimation figures of benchmarks/fetch_reach.py): the
    first critic's Q of the policy's first step on held-out seeds, and the discounted
    return of those episodes, here recomputed by hand."""
    cfg = LearnerConfig(algorithm='ddpg', her=True, learning_starts=100,
                        normalize_observations=True, **ZOO)
    probe = critic_probe(cfg.gamma, episodes=2)
    policy, curve = train(cfg, 200, env=GoalTask(seed=2), seed=2, eval_episodes=2,
                          publish_every=50, probe=probe)
    point = curve[-1]
    assert np.isfinite(point['q_estimate'])
    returns = []
    for seed in eval_seeds(2):
        obs, done, ret, discount = task.reset(seed), False, 0.0, 1.0
        while not done:
            obs, reward, term, trunc, _ = task.step(policy.act(obs, deterministic=True)[0])
            ret += discount * reward
            discount *= cfg.gamma
            done = term or trunc
        returns.append(ret)
    assert point['true_return'] == pytest.approx(np.mean(returns), abs=1e-3)
    assert -(1 - cfg.gamma ** 50) / (1 - cfg.gamma) - 1e-6 <= point['true_return'] <= 0.0


def test_sac_with_her_learns_to_reach_at_the_zoos_settings():
    """rl-zoo3's FetchReach SAC settings, learning_starts 1000 as there; seed 0 reached
    100 % of 30 test episodes after 3,000 steps here (benchmarks/fetch_reach.py)."""
    cfg = LearnerConfig(her=True, learning_starts=1000, normalize_observations=True,
                        seed=0, **ZOO)
    _, curve = train(cfg, 4000, env=GoalTask(seed=0), seed=0, eval_episodes=20,
                     publish_every=50)
    assert curve[-1]['success'] >= 0.8, curve
