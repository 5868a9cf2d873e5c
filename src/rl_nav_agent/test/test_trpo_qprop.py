"""TRPO and Q-Prop: the conjugate-gradient solve, the trust region the accepted step keeps,
a surrogate computed by hand, and the variance Q-Prop's control variate removes."""

import copy
import math

import numpy as np
import pytest
import torch

from rl_nav_agent.algorithms.policy_gradient import PGConfig
from rl_nav_agent.algorithms.qprop import QProp, control_variate_eta
from rl_nav_agent.algorithms.trpo import TRPO, conjugate_gradient, flat, gaussian_kl


def test_conjugate_gradient_solves_a_known_spd_system():
    rng = np.random.default_rng(0)
    m = torch.from_numpy(rng.normal(size=(6, 6)))
    a = m @ m.T + 6 * torch.eye(6, dtype=torch.float64)          # symmetric positive definite
    b = torch.from_numpy(rng.normal(size=6))
    x = conjugate_gradient(lambda v: a @ v, b, iters=6)        # exact in n steps
    torch.testing.assert_close(x, torch.linalg.solve(a, b), rtol=1e-8, atol=1e-8)
    assert torch.equal(conjugate_gradient(lambda v: a @ v, torch.zeros(6, dtype=torch.float64)),
                       torch.zeros(6, dtype=torch.float64))


def test_gaussian_kl_matches_torch_distributions():
    old_m, old_s = torch.tensor([[0.1, -0.3]]), torch.tensor([[-0.5, 0.2]])
    new_m, new_s = torch.tensor([[0.4, 0.0]]), torch.tensor([[-0.2, -0.1]])
    expected = torch.distributions.kl_divergence(
        torch.distributions.Normal(old_m, old_s.exp()),
        torch.distributions.Normal(new_m, new_s.exp())).sum(-1)
    torch.testing.assert_close(gaussian_kl(old_m, old_s, new_m, new_s), expected)


def test_the_surrogate_by_hand():
    """One action dimension, a policy N(0, 1) (zero network, log_std 0): the ratios are set
    to 2 and 0.5 through the old log-probs, advantages 1 and 3 centre to -1 and +1, so
    L = (2 * -1 + 0.5 * 1) / 2 = -0.75."""
    trpo = TRPO(1, 1, PGConfig(hidden=(4,), normalize_obs=False))
    with torch.no_grad():
        for p in trpo.actor.net.parameters():
            p.zero_()
        trpo.actor.log_std.zero_()
    act = torch.tensor([[0.0], [1.0]])
    logp = -0.5 * act[:, 0] ** 2 - 0.5 * math.log(2 * math.pi)
    data = {'obs': torch.zeros(2, 1), 'act': act,
            'log_prob': logp - torch.log(torch.tensor([2.0, 0.5])),
            'adv': torch.tensor([1.0, 3.0])}
    assert trpo.policy_objective(data)().item() == pytest.approx(-0.75, abs=1e-6)


def rollout(n=512, seed=0, obs_dim=3):
    """One robot's segment of a bandit-like task: reward -(a - s_0)^2 per step."""
    rng = np.random.default_rng(seed)
    obs = rng.normal(size=(n, obs_dim)).astype(np.float32)
    act = rng.normal(size=(n, 2)).astype(np.float32)
    rew = -((act - obs[:, :1]) ** 2).sum(1)
    return [('r0', {'obs': obs, 'act': act, 'rew': rew, 'next_obs': obs,
                    'log_prob': np.zeros(n, np.float32),        # replaced below
                    'terminated': np.ones(n, bool), 'truncated': np.zeros(n, bool)})]


def with_behaviour_log_probs(algo, segments):
    """The log-probs the acting policy (the current actor) gave its actions."""
    for _, seg in segments:
        with torch.no_grad():
            obs = torch.from_numpy(algo.normalise(seg['obs']))
            seg['log_prob'] = algo.actor.distribution(obs).log_prob(
                torch.from_numpy(seg['act'])).sum(-1).numpy()
    return segments


@pytest.mark.parametrize('cls', [TRPO, QProp])
def test_the_accepted_step_improves_the_surrogate_within_the_kl_bound(cls):
    cfg = PGConfig(hidden=(16,), max_kl=0.005, normalize_obs=False, q_updates=50,
                   q_batch_size=64)
    algo = cls(3, 2, cfg, seed=0)
    segments = with_behaviour_log_probs(algo, rollout())
    if cls is QProp:
        for _, s in segments:
            for i in range(len(s['rew'])):
                algo.observe(s['obs'][i], s['act'][i], s['rew'][i], s['next_obs'][i], True)
    obs = torch.from_numpy(segments[0][1]['obs'])
    with torch.no_grad():
        old_mean, old_log_std = (t.clone() for t in algo.actor(obs))
    before = flat(p.detach() for p in algo.actor.parameters()).clone()
    stats = algo.update(segments)
    assert stats['step_accepted'] == 1.0 and stats['surrogate'] > stats['surrogate_before']
    with torch.no_grad():
        mean, log_std = algo.actor(obs)
        kl = gaussian_kl(old_mean, old_log_std, mean, log_std).mean().item()
    assert 0 < kl <= cfg.max_kl and kl == pytest.approx(stats['kl'], rel=1e-4)
    assert not torch.equal(before, flat(p.detach() for p in algo.actor.parameters()))
    # a trust region too small for any step to improve: the policy stays as it was
    tiny = cls(3, 2, PGConfig(hidden=(16,), max_kl=1e-12, line_search_steps=2,
                              normalize_obs=False, q_updates=0), seed=0)
    before = flat(p.detach() for p in tiny.actor.parameters()).clone()
    stats = tiny.update(with_behaviour_log_probs(tiny, rollout()))
    if stats['step_accepted'] == 0.0:
        assert torch.equal(before, flat(p.detach() for p in tiny.actor.parameters()))
    else:                                   # or a step within even that region
        assert stats['kl'] <= 1e-12


@pytest.mark.parametrize('cls', [TRPO, QProp])
def test_normalised_observations_are_updated_before_the_step_it_bounds(cls):
    """With running observation statistics, the step sees the rollout normalised with
    statistics that include it, and the published policy (new weights, the statistics now)
    stays within max_kl of the old weights under the same statistics: updated after the
    step, the statistics would move the policy outside the trust region."""
    cfg = PGConfig(hidden=(16,), max_kl=0.005, q_updates=0)
    algo = cls(3, 2, cfg, seed=0)
    segments = rollout()
    for _, seg in segments:                   # far from the initial statistics (0, 1)
        seg['obs'] += 50.0
        seg['next_obs'] = seg['obs']
    segments = with_behaviour_log_probs(algo, segments)
    old_actor = copy.deepcopy(algo.actor)
    seen, step = {}, algo.trust_region_step

    def spy(objective, obs):
        seen['obs'] = obs
        return step(objective, obs)
    algo.trust_region_step = spy
    stats = algo.update(segments)
    assert abs(float(seen['obs'].mean())) < 0.5, float(seen['obs'].mean())
    assert stats['step_accepted'] == 1.0
    obs = torch.from_numpy(algo.normalise(segments[0][1]['obs']))
    with torch.no_grad():
        kl = gaussian_kl(*old_actor(obs), *algo.actor(obs)).mean().item()
    assert 0 < kl <= cfg.max_kl


class TrueQ(torch.nn.Module):
    """Q(s, a) = -(a - 2 s)^2 of the one-step task below."""

    def forward(self, obs, act):
        return -((act - 2 * obs) ** 2).sum(-1)


def gradient_estimates(algo, objective_of, spread=1.0, batches=300, n=32, seed=0):
    """The policy gradient each of `batches` independent batches gives (flattened);
    states s ~ N(1, spread^2)."""
    rng = np.random.default_rng(seed)
    params = list(algo.actor.parameters())
    grads = []
    for _ in range(batches):
        obs = torch.from_numpy(rng.normal(1.0, spread, size=(n, 1)).astype(np.float32))
        with torch.no_grad():
            dist = algo.actor.distribution(obs)
            act = dist.sample()
            logp = dist.log_prob(act).sum(-1)
            mean, std = dist.mean, dist.stddev
            reward = -((act - 2 * obs) ** 2).sum(-1)
            value = -(((mean - 2 * obs) ** 2) + std ** 2).sum(-1)     # E_a[reward]
        data = {'obs': obs, 'act': act, 'log_prob': logp, 'adv': reward - value}
        grads.append(flat(torch.autograd.grad(objective_of(data)(), params)).numpy())
    return np.array(grads)


@pytest.mark.parametrize('spread,ratio', [(0.0, 0.2), (1.0, 0.3)])
def test_the_control_variate_lowers_the_variance_of_the_gradient_estimate(spread, ratio):
    """One-step task, reward -(a - 2 s)^2, exact advantages: the same batches give TRPO's
    likelihood-ratio gradient and Q-Prop's (critic = the true Q). Both estimate the same
    gradient; Q-Prop's spread is much smaller. Measured over seeds 0-2: 11-12 % of the
    variance left at one state (spread 0: the quadratic remainder of the advantage), 15-19 %
    with states drawn from N(1, 1) (the analytic term carries the states' own spread)."""
    torch.manual_seed(0)
    qprop = QProp(1, 1, PGConfig(hidden=(8,), normalize_obs=False), seed=0)
    qprop.q = TrueQ()
    plain = TRPO(1, 1, PGConfig(hidden=(8,), normalize_obs=False), seed=0)
    plain.actor.load_state_dict(qprop.actor.state_dict())
    g_lr = gradient_estimates(plain, plain.policy_objective, spread)
    g_qp = gradient_estimates(qprop, qprop.policy_objective, spread)
    var_lr, var_qp = g_lr.var(0).sum(), g_qp.var(0).sum()
    assert var_qp < ratio * var_lr, (var_qp, var_lr)
    # the same expected gradient (within the likelihood-ratio estimate's standard error)
    se = np.sqrt(g_lr.var(0) / len(g_lr))
    assert (np.abs(g_lr.mean(0) - g_qp.mean(0)) < 4 * se + 1e-6).all()
    assert qprop._cv_stats['eta'] == 1.0 and qprop._cv_stats['cv_correlation'] > 0.5


def test_eta_follows_the_covariance_sign():
    adv, cv = torch.tensor([1.0, 2.0, 3.0]), torch.tensor([0.5, 1.0, 2.0])
    assert control_variate_eta(adv, cv, 'conservative') == 1.0
    assert control_variate_eta(adv, -cv, 'conservative') == 0.0
    assert control_variate_eta(adv, -cv, 'aggressive') == -1.0
    with pytest.raises(ValueError, match='qprop_eta'):
        control_variate_eta(adv, cv, 'bold')
