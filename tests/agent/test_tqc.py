"""SAC with TQC's quantile critics: the quantile Huber loss by hand and by what it
estimates, the truncated target, and checkpoints of the other kind refused (its learning
test is beside SAC's, in test_sac_and_weights.py)."""

import numpy as np
import pytest
import torch

from rl_nav_agent.algorithms.sac import SAC, SACConfig, quantile_huber_loss


def test_quantile_huber_loss_by_hand():
    # one quantile (tau 0.5) at 0 against an atom at 2: Huber 2 - 0.5, weight 0.5
    assert quantile_huber_loss(torch.zeros(1, 1, 1), torch.tensor([[2.0]])).item() == \
        pytest.approx(0.75)
    # two quantiles (tau 0.25, 0.75) at 0 against -1: Huber 0.5, weights 0.75 and 0.25
    assert quantile_huber_loss(torch.zeros(1, 1, 2), torch.tensor([[-1.0]])).item() == \
        pytest.approx((0.75 * 0.5 + 0.25 * 0.5) / 2)


def test_minimising_the_loss_finds_the_quantiles_of_the_targets():
    g = torch.Generator().manual_seed(0)
    atoms = 100.0 * torch.rand(1, 4000, generator=g)      # U(0, 100): Huber's linear part
    z = torch.zeros(1, 1, 4, requires_grad=True)
    opt = torch.optim.Adam([z], lr=1.0)
    for _ in range(600):
        opt.zero_grad()
        quantile_huber_loss(z, atoms).backward()
        opt.step()
    np.testing.assert_allclose(z.detach().flatten(), [12.5, 37.5, 62.5, 87.5], atol=2.5)


def test_the_target_pools_both_critics_and_drops_the_largest_atoms():
    sac = SAC(3, 1, SACConfig(hidden=(8,), gamma=0.9, quantiles=3, quantiles_dropped=1))
    atoms = torch.tensor([[[5.0, 1.0, 3.0]], [[2.0, 9.0, 4.0]]])    # (critic, row, quantile)
    sac.q_target = lambda obs, act: atoms                 # a fixed critic: the rule alone
    sac.actor.sample = lambda obs, generator=None: (torch.zeros(1, 1), torch.zeros(1))
    batch = {'next_obs': torch.zeros(1, 3), 'rew': torch.tensor([1.0]),
             'terminated': torch.tensor([0.0])}
    # pooled and sorted: 1 2 3 4 5 9; two critics x one dropped: 9 and 5 go
    np.testing.assert_allclose(sac.critic_target(batch), [[1.9, 2.8, 3.7, 4.6]], rtol=1e-6)
    batch['terminated'] = torch.tensor([1.0])
    np.testing.assert_allclose(sac.critic_target(batch), [[1.0] * 4])


def test_checkpoints_of_the_other_critics_are_refused_by_name():
    tqc = SAC(4, 2, SACConfig(hidden=(16,), quantiles=5))
    plain = SAC(4, 2, SACConfig(hidden=(16,)))
    with pytest.raises(ValueError, match='quantiles'):
        plain.load_state_dict(tqc.state_dict())
    with pytest.raises(ValueError, match='quantiles'):
        tqc.load_state_dict(plain.state_dict())
    with pytest.raises(ValueError, match='crossq'):
        SACConfig(quantiles=25, crossq=True)
    with pytest.raises(ValueError, match='quantiles_dropped'):
        SACConfig(quantiles=2, quantiles_dropped=2)
