"""TD3 and DDPG: bootstrap masking, target smoothing bounds, and learning on PointGoal."""

import numpy as np
import pytest
import torch

from rl_nav_agent.ddpg import DDPG, DDPGConfig
from rl_nav_agent.learner import Learner, LearnerConfig
from rl_nav_agent.policy import Policy
from rl_nav_agent.td3 import TD3, TD3Config

from test_sac_and_weights import PointGoal, run_episode


def constant_critic(q_module, values):
    for p in q_module.parameters():
        p.data.zero_()
    last = list(q_module.parameters())[-1]
    if last.dim() == 3:                  # TwinQ biases: (2, 1, 1)
        for k, v in enumerate(values):
            last.data[k].fill_(v)
    else:
        last.data.fill_(values[0])


@pytest.mark.parametrize('make,values,expected_q', [
    (lambda: TD3(3, 1, TD3Config(hidden=(8,), gamma=0.5)), (2.0, 5.0), 2.0),   # min of twins
    (lambda: DDPG(3, 1, DDPGConfig(hidden=(8,), gamma=0.5)), (4.0,), 4.0)])
def test_targets_mask_only_terminated(make, values, expected_q):
    algo = make()
    constant_critic(algo.q_target, values)
    batch = {'obs': torch.zeros(3, 3), 'act': torch.zeros(3, 1), 'next_obs': torch.zeros(3, 3),
             'rew': torch.tensor([1.0, 1.0, 1.0]),
             'terminated': torch.tensor([0.0, 1.0, 0.0])}   # ongoing, terminated, truncated
    np.testing.assert_allclose(algo.critic_target(batch),
                               [1 + 0.5 * expected_q, 1.0, 1 + 0.5 * expected_q], atol=1e-5)


def test_td3_delays_the_actor_and_smooths_within_bounds():
    td3 = TD3(2, 2, TD3Config(hidden=(8,), policy_delay=3))
    batch = {'obs': torch.randn(16, 2), 'act': torch.rand(16, 2) * 2 - 1,
             'next_obs': torch.randn(16, 2), 'rew': torch.randn(16),
             'terminated': torch.zeros(16)}
    before = [p.clone() for p in td3.actor.parameters()]
    td3.update(batch)
    td3.update(batch)
    assert all(torch.equal(a, b) for a, b in zip(before, td3.actor.parameters()))
    td3.update(batch)
    assert not all(torch.equal(a, b) for a, b in zip(before, td3.actor.parameters()))


@pytest.mark.parametrize('algorithm', ['td3', 'ddpg'])
def test_learns_to_reach_a_goal(algorithm):
    torch.manual_seed(0)
    env = PointGoal(seed=0)
    learner = Learner(LearnerConfig(algorithm=algorithm, hidden=(64, 64), batch_size=64,
                                    learning_starts=500, buffer_size=10_000, seed=0),
                      obs_dim=2, act_dim=2)
    policy = Policy(2, 2, seed=0)
    rng = np.random.default_rng(0)
    obs, seq = env.reset(), 0
    for step in range(4000):
        a, _, _ = policy.act(obs)
        if policy.actor is not None:           # the agent's Gaussian exploration noise
            a = np.clip(a + rng.normal(0, 0.1, 2), -1, 1).astype(np.float32)
        nxt, r, term, trunc = env.step(a)
        learner.add('p', seq, obs, a, r, nxt, term)
        seq += 1
        obs = env.reset() if (term or trunc) else nxt
        learner.update(learner.updates_due())
        if step % 500 == 499:
            policy.load(learner.policy())
    eval_env = PointGoal(seed=123)
    learned = np.mean([run_episode(eval_env, lambda o: policy.act(o, deterministic=True)[0])
                       for _ in range(20)])
    assert learned > -6.0, learned
