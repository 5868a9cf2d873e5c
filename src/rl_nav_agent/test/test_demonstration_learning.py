"""Learning from demonstrations (training/learner.py): a buffer of their own, n-step chained
like live data, not counted as environment steps; minibatches mixing both."""

import math
from types import SimpleNamespace

import numpy as np
import pytest
import torch

from rl_nav_agent.training.learner import LearnerConfig, make_learner


def demo(seq, reward=1.0, terminated=False, obs=None, act=(0.5, -0.5)):
    obs = np.full(3, seq, np.float32) if obs is None else obs
    return SimpleNamespace(robot_id='expert', sequence=seq, observation=obs,
                           action=np.asarray(act, np.float32), reward=reward,
                           next_observation=obs + 1, terminated=terminated, truncated=False)


def learner(**kw):
    cfg = dict(algorithm='sac', hidden=(16,), batch_size=8, learning_starts=0, n_step=3,
               demo_fraction=0.25)
    cfg.update(kw)
    return make_learner(LearnerConfig(**cfg), 3, 2)


def test_demonstrations_get_their_own_buffer_and_n_step_returns():
    lr = learner()
    stored, rejected = lr.demonstrate([demo(0), demo(1), demo(2, reward=math.nan),
                                       demo(3), demo(4, terminated=True)])
    assert (stored, rejected) == (4, 1)
    assert len(lr.buffer) == 0 and lr.env_steps == 0 and lr.sequences.lost == 0
    # the NaN one broke the chain (a gap in sequence): 0-1 then 3-4 (terminal)
    assert len(lr.demos) == 4
    assert lr.demos.rew[0] == pytest.approx(1 + 0.99)
    assert lr.demos.discount[0] == pytest.approx(0.99 ** 2)
    assert lr.demos.terminated[3] == 1.0 and lr.demos.rew[3] == pytest.approx(1.0)


def test_into_replay_is_a_plain_warm_start():
    lr = learner(demo_fraction=0.0)
    lr.demonstrate([demo(i) for i in range(5)], into_replay=True)
    assert lr.demos is None and len(lr.buffer) == 5 and lr.env_steps == 0
    assert lr.minibatch()['obs'].shape == (8, 3)      # a full minibatch from the buffer


def test_minibatches_mix_the_demonstration_share():
    lr = learner()
    lr.demonstrate([demo(i, obs=np.full(3, 7.0, np.float32)) for i in range(20)])
    for i in range(20):
        lr.add('robot', i, np.zeros(3), np.zeros(2), 0.0, np.zeros(3), False)
    batch = lr.minibatch()
    assert batch['obs'].shape == (8, 3)
    assert torch.all(batch['obs'][6:] == 7.0)       # 0.25 of 8: the last 2 rows
    assert torch.all(batch['obs'][:6] == 0.0)
