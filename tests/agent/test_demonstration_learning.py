"""Learning from demonstrations (training/learner.py, algorithms/bc.py): a buffer of their
own, n-step chained like live data, not counted as environment steps; minibatches mixing
both; a behaviour-cloning term that pulls the actor to the demonstrated actions and fades."""

import math
from types import SimpleNamespace

import numpy as np
import pytest
import torch

from rl_nav_agent.algorithms.bc import bc_loss
from rl_nav_agent.algorithms.networks import SquashedGaussianActor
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
    assert lr.bc_weight() == 0.0 and 'demo' not in lr.minibatch()


def test_minibatches_mix_the_demonstration_share_and_mark_it():
    lr = learner(bc_weight=2.0, bc_updates=100)
    lr.demonstrate([demo(i, obs=np.full(3, 7.0, np.float32)) for i in range(20)])
    for i in range(20):
        lr.add('robot', i, np.zeros(3), np.zeros(2), 0.0, np.zeros(3), False)
    batch = lr.minibatch()
    assert batch['obs'].shape == (8, 3) and batch['demo'].sum() == 2
    assert torch.all(batch['obs'][batch['demo']] == 7.0)
    assert torch.all(batch['obs'][~batch['demo']] == 0.0)
    assert batch['bc_weight'] == 2.0
    lr.update(50)
    assert lr.bc_weight() == pytest.approx(1.0)
    lr.update(60)
    assert lr.bc_weight() == 0.0


def test_bc_loss_is_zero_without_demonstrations_or_weight():
    actor = SquashedGaussianActor(3, 2, (8,))
    q = torch.ones(4)
    batch = {'obs': torch.zeros(4, 3), 'act': torch.zeros(4, 2)}
    assert bc_loss(actor, batch, q).item() == 0.0
    batch.update(demo=torch.tensor([True, False, False, False]), bc_weight=0.0)
    assert bc_loss(actor, batch, q).item() == 0.0
    batch.update(demo=torch.zeros(4, dtype=torch.bool), bc_weight=1.0)
    assert bc_loss(actor, batch, q).item() == 0.0


@pytest.mark.parametrize('algorithm', ['sac', 'td3'])
def test_cloning_pulls_the_actor_to_the_demonstrated_action(algorithm):
    torch.set_num_threads(1)
    target = np.array([0.8, -0.6], np.float32)

    def distance_after(bc):
        lr = learner(algorithm=algorithm, batch_size=32, demo_fraction=0.5, bc_weight=bc,
                     bc_updates=10_000, n_step=1, lr=1e-3)
        rng = np.random.default_rng(0)
        # no reward anywhere: only cloning says which action is right
        lr.demonstrate([demo(i, reward=0.0, obs=rng.normal(size=3).astype(np.float32),
                             act=target) for i in range(200)])
        for i in range(200):    # live data: random actions, no reward to follow
            lr.add('robot', i, rng.normal(size=3), rng.uniform(-1, 1, 2), 0.0,
                   rng.normal(size=3), False)
        lr.update(1000)
        obs = torch.from_numpy(lr.demos.obs[:50])
        with torch.no_grad():
            return float((lr.algo.actor.deterministic(obs) - torch.from_numpy(target))
                         .norm(dim=1).mean())

    cloned, free = distance_after(5.0), distance_after(0.0)
    assert cloned < 0.15 and free > 2 * cloned


def test_policy_averaging_publishes_an_ema_of_the_actor_and_checkpoints_it():
    from rl_nav_agent.training.learner import LearnerBase
    lr = learner(policy_averaging=0.25, demo_fraction=0.0, n_step=1)
    before = {k: v.clone() for k, v in lr.algo.actor.state_dict().items()}
    for i in range(20):
        lr.add('robot', i, np.random.default_rng(i).normal(size=3), np.zeros(2), 1.0,
               np.zeros(3), False)
    lr.update(1)
    live = lr.algo.actor.state_dict()
    published = lr.published_actor().state_dict()
    for k in before:          # one update: avg = before + 0.25 (live - before)
        assert torch.allclose(published[k], before[k] + 0.25 * (live[k] - before[k]),
                              atol=1e-6)
    assert any(not torch.equal(published[k], live[k]) for k in live)
    bundle = lr.new_policy_version()
    assert all(np.allclose(bundle.tensors[k], published[k].numpy()) for k in published)
    state = lr.state()
    assert all(np.allclose(LearnerBase.policy_from_state(state).tensors[k],
                           published[k].numpy()) for k in published)
    again = learner(policy_averaging=0.25, demo_fraction=0.0, n_step=1)
    again.restore(state)
    assert all(torch.equal(again.published_actor().state_dict()[k], published[k])
               for k in published)
    plain = learner(demo_fraction=0.0)
    assert plain.published_actor() is plain.algo.actor


@pytest.mark.parametrize('algorithm', ['sac', 'td3'])
def test_the_learning_rate_falls_linearly_to_its_floor_in_every_optimiser(algorithm):
    lr = learner(algorithm=algorithm, lr=1e-3, lr_decay_updates=4, lr_final=0.25,
                 demo_fraction=0.0, n_step=1)
    for i in range(20):
        lr.add('robot', i, np.random.default_rng(i).normal(size=3), np.zeros(2), 1.0,
               np.zeros(3), False)
    optimisers = [v for v in vars(lr.algo).values() if isinstance(v, torch.optim.Optimizer)]
    assert len(optimisers) == (3 if algorithm == 'sac' else 2)   # actor, critic (, alpha)
    seen = []
    for _ in range(6):
        lr.update(1)
        seen.append({g['lr'] for opt in optimisers for g in opt.param_groups})
    # the rate each update used: 1e-3 at update 0, down 1.875e-4 per update, floor 2.5e-4
    expected = [1e-3, 8.125e-4, 6.25e-4, 4.375e-4, 2.5e-4, 2.5e-4]
    assert [len(s) for s in seen] == [1] * 6
    assert [s.pop() for s in seen] == pytest.approx(expected)
    assert learner(lr=1e-3, demo_fraction=0.0).learning_rate() == 1e-3   # off: constant
