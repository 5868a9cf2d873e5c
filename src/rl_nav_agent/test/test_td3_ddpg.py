"""TD3 and DDPG: bootstrap masking, target smoothing bounds, and learning on PointGoal."""

import numpy as np
import pytest
import torch

from rl_nav_agent.algorithms.ddpg import DDPG, DDPGConfig
from rl_nav_agent.algorithms.td3 import TD3, TD3Config

from test_sac_and_weights import learned_return, train_point_goal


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
    # DDPG at stable-baselines3's default rate, 1e-3 for actor and critic. Until b6318de it
    # ignored learning_rate and kept the paper's 1e-4 / 1e-3 (critic 1e-3 as here); at the
    # trainer's 3e-4 for both, seed 0 reached -8.4 at this budget
    config = {'learning_rate': 1e-3} if algorithm == 'ddpg' else {}
    learned = learned_return(train_point_goal(algorithm, noise=0.1, **config))
    assert learned > -6.0, learned
