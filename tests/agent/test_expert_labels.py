"""Expert labels on the learner's own states (algorithms/expert_labels.py, the labelled
replay buffer, training/learner.py): the label rides with its transition through n-step
chaining, bad labels are dropped without losing the transition, the Q filter keeps only
rows where the critic prefers the expert, and the loss pulls the actor to the labels."""

import numpy as np
import pytest
import torch

from rl_nav_agent.algorithms.expert_labels import expert_label_loss
from rl_nav_agent.algorithms.networks import SquashedGaussianActor
from rl_nav_agent.training.learner import LearnerConfig, make_learner


def learner(**kw):
    cfg = dict(algorithm='sac', hidden=(16,), batch_size=8, learning_starts=0, n_step=3,
               expert_weight=1.0)
    cfg.update(kw)
    return make_learner(LearnerConfig(**cfg), 3, 2)


def add(lr, seq, label, terminated=False):
    return lr.add('robot', seq, np.full(3, seq, np.float32), np.zeros(2, np.float32), 1.0,
                  np.full(3, seq + 1, np.float32), terminated, expert_action=label)


@pytest.mark.parametrize('n_step', [1, 3])
def test_each_stored_row_carries_the_label_of_its_first_state(n_step):
    lr = learner(n_step=n_step)
    labels = [(0.1, 0.2), None, (0.5, -0.5), (np.nan, 0.0), (0.3, 0.3, 0.3), (0.7, 0.7)]
    for seq, label in enumerate(labels):
        assert add(lr, seq, label, terminated=seq == len(labels) - 1)
    assert lr.bad_labels == 2 and lr.rejected == 0 and len(lr.buffer) == len(labels)
    by_first_obs = {int(lr.buffer.obs[i, 0]): lr.buffer.expert_act[i]
                    for i in range(len(lr.buffer))}
    np.testing.assert_allclose(by_first_obs[0], (0.1, 0.2), rtol=1e-6)
    np.testing.assert_allclose(by_first_obs[2], (0.5, -0.5))
    np.testing.assert_allclose(by_first_obs[5], (0.7, 0.7), rtol=1e-6)
    for unlabelled in (1, 3, 4):
        assert np.all(np.isnan(by_first_obs[unlabelled]))
    assert lr.buffer.act.shape[1] == 2 and np.all(lr.buffer.act[:len(labels)] == 0)


def test_without_a_weight_the_buffer_keeps_no_labels_and_batches_carry_none():
    lr = learner(expert_weight=0.0)
    for seq in range(10):
        add(lr, seq, (0.5, 0.5))
    assert lr.buffer.expert_act is None and 'expert_act' not in lr.minibatch()


def test_demonstration_rows_of_a_mixed_minibatch_are_unlabelled():
    lr = learner(demo_fraction=0.5, n_step=1)
    from types import SimpleNamespace
    lr.demonstrate([SimpleNamespace(robot_id='expert', sequence=i,
                                    observation=np.full(3, 9.0, np.float32),
                                    action=np.zeros(2, np.float32), reward=0.0,
                                    next_observation=np.zeros(3, np.float32),
                                    terminated=False, truncated=False) for i in range(10)])
    for seq in range(10):
        add(lr, seq, (0.5, 0.5))
    batch = lr.minibatch()
    assert batch['expert_weight'] == 1.0 and batch['expert_q_filter'] is True
    assert torch.all(torch.isnan(batch['expert_act'][batch['demo']]))
    assert torch.all(batch['expert_act'][~batch['demo']] == 0.5)


def test_only_sac_takes_expert_labels():
    with pytest.raises(ValueError, match='SAC actor loss'):
        learner(algorithm='td3')


class ConstantCritic(torch.nn.Module):
    """Twin Q of shape (2, rows): `prefer` for the rows whose action equals it, else 0."""

    def __init__(self, prefer):
        super().__init__()
        self.prefer = torch.tensor(prefer)

    def forward(self, obs, act):
        hit = torch.isclose(act, self.prefer).all(dim=1).float()
        return torch.stack([hit, hit])


def test_the_q_filter_keeps_only_rows_where_the_critic_prefers_the_expert():
    torch.manual_seed(0)
    actor = SquashedGaussianActor(3, 2, (8,))
    labels = torch.tensor([[0.5, 0.5], [0.5, 0.5], [np.nan, np.nan], [0.5, 0.5]])
    batch = {'obs': torch.randn(4, 3), 'expert_act': labels, 'expert_weight': 1.0}
    q_pi = torch.full((4,), 2.0)
    loss, kept = expert_label_loss(actor, ConstantCritic((0.5, 0.5)), batch, q_pi)
    assert kept == 1.0 and loss.item() > 0
    mu = actor.deterministic(batch['obs'][[0, 1, 3]])
    expected = 2.0 * ((mu - 0.5) ** 2).sum(-1).mean()
    assert loss.item() == pytest.approx(expected.item(), rel=1e-5)
    # a critic that values no action above another: the filter drops every row
    loss, kept = expert_label_loss(actor, ConstantCritic((9.0, 9.0)), batch, q_pi)
    assert kept == 0.0 and loss.item() == 0.0
    batch['expert_q_filter'] = False
    loss, kept = expert_label_loss(actor, ConstantCritic((9.0, 9.0)), batch, q_pi)
    assert kept == 1.0 and loss.item() == pytest.approx(expected.item(), rel=1e-5)
    batch['expert_weight'] = 0.0
    assert expert_label_loss(actor, ConstantCritic((9.0, 9.0)), batch, q_pi)[0].item() == 0


def test_labels_pull_the_actor_to_the_expert_where_no_reward_says_anything():
    torch.set_num_threads(1)
    target = np.array([0.8, -0.6], np.float32)

    def distance_after(weight):
        lr = learner(batch_size=32, n_step=1, lr=1e-3, expert_weight=weight,
                     expert_q_filter=False)
        rng = np.random.default_rng(0)
        for i in range(300):     # random actions, no reward: only the labels teach
            lr.add('robot', i, rng.normal(size=3), rng.uniform(-1, 1, 2), 0.0,
                   rng.normal(size=3), False, expert_action=target if weight else None)
        lr.update(800)
        obs = torch.from_numpy(lr.buffer.obs[:50])
        with torch.no_grad():
            return float((lr.algo.actor.deterministic(obs) - torch.from_numpy(target))
                         .norm(dim=1).mean())

    labelled, free = distance_after(5.0), distance_after(0.0)
    assert labelled < 0.2 and free > 2 * labelled
