"""n-step returns (algorithms/nstep.py) and their use in the learner and the SAC target."""

import numpy as np
import pytest
import torch

from rl_nav_agent.algorithms.nstep import NStep
from rl_nav_agent.algorithms.sac import SAC, SACConfig
from rl_nav_agent.training.learner import LearnerConfig, make_learner


def feed(chain, rewards, ends=(), gaps=()):
    out, seq = [], 0
    for k, r in enumerate(rewards):
        seq += 2 if k in gaps else 1
        term = ends.get(k) == 'terminated' if isinstance(ends, dict) else False
        trunc = ends.get(k) == 'truncated' if isinstance(ends, dict) else False
        out += chain.add(seq, f's{k}', f'a{k}', r, f's{k + 1}', term, trunc)
    return out


def test_full_windows_sum_n_discounted_rewards():
    out = feed(NStep(3, 0.5), [1.0, 2.0, 4.0, 8.0])
    assert [(o[0], o[3], o[4], o[5]) for o in out] == [
        ('s0', 's3', False, 0.125), ('s1', 's4', False, 0.125)]
    assert [o[2] for o in out] == [1 + 0.5 * 2 + 0.25 * 4, 2 + 0.5 * 4 + 0.25 * 8]


def test_an_episode_end_flushes_shorter_returns():
    out = feed(NStep(3, 0.5), [1.0, 2.0], ends={1: 'terminated'})
    assert [(o[0], o[2], o[3], o[4], o[5]) for o in out] == [
        ('s0', 2.0, 's2', True, 0.25), ('s1', 2.0, 's2', True, 0.5)]
    out = feed(NStep(3, 0.5), [1.0, 2.0], ends={1: 'truncated'})
    assert [(o[4], o[5]) for o in out] == [(False, 0.25), (False, 0.5)]   # bootstraps


def test_nothing_is_chained_across_a_sequence_gap():
    out = feed(NStep(3, 0.5), [1.0, 2.0, 4.0], gaps={2})
    # s0, s1 are flushed when the gap shows; s2 waits for more
    assert [(o[0], o[3], o[5]) for o in out] == [('s0', 's2', 0.25), ('s1', 's2', 0.5)]


def test_the_learner_stores_n_step_transitions_per_publisher():
    learner = make_learner(LearnerConfig(algorithm='sac', hidden=(8,), n_step=3, gamma=0.5,
                                         learning_starts=1), 2, 2)
    for k in range(4):
        for robot in ('a', 'b'):
            learner.add(robot, k, np.full(2, k), np.zeros(2), 1.0, np.full(2, k + 1),
                        False)
    assert len(learner.buffer) == 4                     # two full windows per robot
    np.testing.assert_allclose(learner.buffer.rew[:4], 1.75)
    np.testing.assert_allclose(learner.buffer.discount[:4], 0.125)
    np.testing.assert_allclose(learner.buffer.next_obs[:4, 0], [3, 3, 4, 4])


def test_sac_bootstraps_with_each_transitions_discount():
    sac = SAC(2, 1, SACConfig(hidden=(4,), gamma=0.9))
    batch = {'obs': torch.zeros(2, 2), 'act': torch.zeros(2, 1), 'next_obs': torch.zeros(2, 2),
             'rew': torch.zeros(2), 'terminated': torch.zeros(2)}
    one = sac.critic_target(dict(batch, discount=torch.tensor([0.9, 0.9])))
    torch.manual_seed(0)
    generator_state = sac.generator.get_state()
    sac.generator.set_state(generator_state)
    base = sac.critic_target(dict(batch, discount=torch.tensor([1.0, 1.0])))
    sac.generator.set_state(generator_state)
    three = sac.critic_target(dict(batch, discount=torch.tensor([0.729, 0.729])))
    torch.testing.assert_close(three, base * 0.729)
    assert one.shape == (2,)
    with pytest.raises(ValueError):
        NStep(0, 0.9)
