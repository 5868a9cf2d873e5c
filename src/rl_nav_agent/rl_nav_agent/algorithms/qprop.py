"""Q-Prop (Gu et al. 2017): the on-policy policy gradient with an off-policy critic as a
control variate, taken as a TRPO step (trpo.py).

A critic Q_w(s, a) learns off-policy, DDPG-style, from a replay buffer of every transition
received (of any policy version): y = r + gamma^m (1 - terminated) Q_w'(s', mu(s')), with a
Polyak-averaged target Q_w'. Its first-order Taylor expansion around the policy mean mu(s),

  A_bar(s, a) = grad_a Q_w(s, a)|_{a = mu(s)} . (a - mu(s)),

has a known expectation under the policy (zero), so it can be subtracted from the GAE
advantage A_hat in the likelihood-ratio term and added back analytically:

  grad J = E[grad log pi(a|s) (A_hat - eta A_bar)] + eta E[grad_a Q_w(s, mu(s)) grad mu(s)].

eta is one number per batch, from the sign of the sample covariance of A_hat and A_bar
(`qprop_eta`): conservative, eta = 1 if it is positive, else 0 (plain TRPO); aggressive,
eta = sign(cov). The surrogate that TRPO's step and line search maximise is

  L(theta) = E[ratio (A_hat - eta A_bar)] + eta E[grad_a Q_w . mu_theta(s)]

(A_hat centred, as in TRPO). Before each policy step the critic does `q_updates` minibatch
updates.
"""

from __future__ import annotations

import copy

import numpy as np
import torch

from rl_nav_agent.algorithms.networks import QNetwork, adam, seeded
from rl_nav_agent.algorithms.policy_gradient import PGConfig
from rl_nav_agent.algorithms.replay_buffer import ReplayBuffer, discount_of
from rl_nav_agent.algorithms.trpo import TRPO


def control_variate_eta(adv: torch.Tensor, cv: torch.Tensor, variant: str) -> float:
    """eta of the batch: from the sign of the sample covariance of A_hat and A_bar."""
    cov = float(((adv - adv.mean()) * (cv - cv.mean())).mean())
    if variant == 'conservative':
        return 1.0 if cov > 0 else 0.0
    if variant == 'aggressive':
        return float(np.sign(cov))
    raise ValueError(f"qprop_eta must be 'conservative' or 'aggressive', got {variant!r}")


class QProp(TRPO):
    algorithm = 'qprop'

    def __init__(self, obs_dim: int, act_dim: int, cfg: PGConfig = PGConfig(), seed: int = 0):
        super().__init__(obs_dim, act_dim, cfg, seed)
        with torch.random.fork_rng(devices=[]):
            self.q = QNetwork(obs_dim, act_dim, cfg.hidden, 'relu')
        seeded(self.generator, self.q)
        self.q_target = copy.deepcopy(self.q).requires_grad_(False)
        self.q_opt = adam(self.q.parameters(), cfg.q_lr)
        self.replay = ReplayBuffer(obs_dim, act_dim, cfg.q_buffer_size, seed=seed,
                                   gamma=cfg.gamma)
        self.q_loss = float('nan')

    def observe(self, obs, act, reward: float, next_obs, terminated: bool):
        """Every transition, of whichever policy version, trains the critic."""
        self.replay.add(obs, act, reward, next_obs, terminated)

    # ---- the off-policy critic --------------------------------------------------------
    def _normalised(self, obs: torch.Tensor) -> torch.Tensor:
        return torch.from_numpy(self.normalise(obs.numpy())) if self.obs_rms is not None \
            else obs

    def fit_q(self) -> float:
        cfg = self.cfg
        if len(self.replay) < cfg.q_batch_size:
            return float('nan')
        losses = []
        for _ in range(cfg.q_updates):
            batch = self.replay.sample(cfg.q_batch_size)
            obs, nxt = self._normalised(batch['obs']), self._normalised(batch['next_obs'])
            with torch.no_grad():
                next_act = self.actor(nxt)[0]
                target = batch['rew'] + discount_of(batch, cfg.gamma) * (
                    1 - batch['terminated']) * self.q_target(nxt, next_act)
            loss = ((self.q(obs, batch['act']) - target) ** 2).mean()
            self.q_opt.zero_grad(set_to_none=True)
            loss.backward()
            self.q_opt.step()
            with torch.no_grad():
                torch._foreach_lerp_(list(self.q_target.parameters()),
                                     list(self.q.parameters()), cfg.tau)
            losses.append(loss.item())
        return float(np.mean(losses))

    # ---- the policy objective ---------------------------------------------------------
    def policy_objective(self, data: dict):
        obs, act, adv = data['obs'], data['act'], data['adv']
        with torch.no_grad():
            mu = self.actor(obs)[0]
        at_mean = mu.clone().requires_grad_(True)
        grad_q = torch.autograd.grad(self.q(obs, at_mean).sum(), at_mean)[0]
        cv = (grad_q * (act - mu)).sum(-1)                       # A_bar
        eta = control_variate_eta(adv, cv, self.cfg.qprop_eta)
        centred = adv - adv.mean()
        self._cv_stats = {'eta': eta, 'cv_correlation': float(
            torch.corrcoef(torch.stack([adv, cv]))[0, 1]) if len(adv) > 1 else float('nan')}

        def objective():
            mean = self.actor(obs)[0]
            logp = self.actor.distribution(obs).log_prob(act).sum(-1)
            ratio = torch.exp(logp - data['log_prob'])
            return ((ratio * (centred - eta * cv)).mean()
                    + eta * (grad_q * mean).sum(-1).mean())
        return objective

    def update(self, segments) -> dict:
        self.q_loss = self.fit_q()
        stats = super().update(segments)
        stats.update(self._cv_stats, q_loss=self.q_loss)
        return stats

    # ---- checkpoints (the replay buffer is not kept) ----------------------------------
    def state_dict(self) -> dict:
        return {**super().state_dict(), 'q': self.q.state_dict(),
                'q_target': self.q_target.state_dict(), 'q_opt': self.q_opt.state_dict()}

    def load_state_dict(self, state: dict):
        super().load_state_dict(state)
        self.q.load_state_dict(state['q'])
        self.q_target.load_state_dict(state['q_target'])
        self.q_opt.load_state_dict(state['q_opt'])
