"""TRPO (Schulman et al. 2015): a natural-gradient step on the importance-sampled
surrogate, as large as the trust region allows, then a value baseline fitted on its own.

  maximise L(theta) = E[pi_theta(a|s) / pi_old(a|s) * A]
  subject to  mean_s KL(pi_old(.|s) || pi_theta(.|s)) <= max_kl

- g = grad L at theta_old; the step direction x = F^-1 g from `cg_iters` conjugate-gradient
  iterations on Fisher-vector products (Hessian-vector products of the mean KL, plus
  `cg_damping` * v; F itself is never formed);
- the largest step in that direction within the quadratic model of the KL,
  beta = sqrt(2 max_kl / x^T F x);
- a backtracking line search (beta, beta * shrink, beta * shrink^2, ...; `line_search_steps`)
  accepts the first step that improves the surrogate and keeps the measured mean KL within
  max_kl; if none does, the policy stays as it was;
- the value function (GAE baseline) is fitted afterwards by Adam on the returns, `epochs`
  passes over minibatches, so the policy step never moves it.

The policy's objective is a method (policy_objective) so that Q-Prop (qprop.py) can take
the same step on its control-variate objective.
"""

from __future__ import annotations

import math

import numpy as np
import torch

from rl_nav_agent.algorithms.networks import adam
from rl_nav_agent.algorithms.policy_gradient import PGConfig, PolicyGradient


def conjugate_gradient(matvec, b: torch.Tensor, iters: int = 10,
                       tol: float = 1e-10) -> torch.Tensor:
    """x with A x = b for a symmetric positive-definite A given only as matvec(v) = A v."""
    x = torch.zeros_like(b)
    r = b.clone()
    p = b.clone()
    rr = r @ r
    for _ in range(iters):
        if rr <= tol:
            break
        ap = matvec(p)
        alpha = rr / (p @ ap)
        x += alpha * p
        r -= alpha * ap
        rr_new = r @ r
        p = r + (rr_new / rr) * p
        rr = rr_new
    return x


def gaussian_kl(old_mean, old_log_std, mean, log_std) -> torch.Tensor:
    """KL(N(old) || N(new)) per sample, summed over the action dimensions."""
    var_ratio = torch.exp(2 * (old_log_std - log_std))
    return (0.5 * (var_ratio + ((mean - old_mean) / log_std.exp()) ** 2 - 1)
            + log_std - old_log_std).sum(-1)


def flat(tensors) -> torch.Tensor:
    return torch.cat([t.reshape(-1) for t in tensors])


def set_flat(params, vector: torch.Tensor):
    with torch.no_grad():
        start = 0
        for p in params:
            n = p.numel()
            p.copy_(vector[start:start + n].view_as(p))
            start += n


class TRPO(PolicyGradient):
    algorithm = 'trpo'

    def __init__(self, obs_dim: int, act_dim: int, cfg: PGConfig = PGConfig(), seed: int = 0):
        super().__init__(obs_dim, act_dim, cfg, seed)
        # the policy moves only by the trust-region step: Adam fits the value function
        self.opt = adam(self.critic.parameters(), self.cfg.lr, eps=1e-5)

    # ---- the policy step --------------------------------------------------------------
    def policy_objective(self, data: dict):
        """A function of the current actor giving the surrogate to maximise (a scalar
        tensor): the mean importance-weighted advantage, centred (a baseline). Scaling it
        would change nothing: the step is sized by the KL and the line search only asks
        for an improvement."""
        adv = data['adv'] - data['adv'].mean()

        def objective():
            logp = self.actor.distribution(data['obs']).log_prob(data['act']).sum(-1)
            return (torch.exp(logp - data['log_prob']) * adv).mean()
        return objective

    def trust_region_step(self, objective, obs: torch.Tensor) -> dict:
        """One natural-gradient step on objective() within max_kl of the current policy
        (at the states obs), with the backtracking line search; returns its statistics."""
        cfg = self.cfg
        params = list(self.actor.parameters())
        with torch.no_grad():
            # clones: log_std is a view of the parameter the step moves
            old_mean, old_log_std = (t.detach().clone() for t in self.actor(obs))

        def mean_kl():
            mean, log_std = self.actor(obs)
            return gaussian_kl(old_mean, old_log_std, mean, log_std).mean()

        surrogate = objective()
        g = flat(torch.autograd.grad(surrogate, params))
        grad_kl = flat(torch.autograd.grad(mean_kl(), params, create_graph=True))

        def fisher_vector(v):
            hv = torch.autograd.grad(grad_kl @ v, params, retain_graph=True)
            return flat(hv) + cfg.cg_damping * v

        stats = {'surrogate_before': surrogate.item(), 'kl': 0.0, 'line_search_steps': 0,
                 'step_accepted': 0.0, 'grad_norm': g.norm().item()}
        if not torch.isfinite(g).all() or g.norm() == 0:
            return stats
        x = conjugate_gradient(fisher_vector, g, cfg.cg_iters)
        xfx = float(x @ fisher_vector(x))
        if not math.isfinite(xfx) or xfx <= 0:
            return stats
        full_step = math.sqrt(2 * cfg.max_kl / xfx) * x
        old = flat(p.detach() for p in params).clone()
        for k in range(cfg.line_search_steps):
            set_flat(params, old + cfg.line_search_shrink ** k * full_step)
            with torch.no_grad():
                value, kl = objective().item(), mean_kl().item()
            if math.isfinite(value) and kl <= cfg.max_kl and value > stats['surrogate_before']:
                stats.update(kl=kl, line_search_steps=k + 1, step_accepted=1.0,
                             surrogate=value)
                return stats
        set_flat(params, old)            # no step improved within the trust region
        stats['line_search_steps'] = cfg.line_search_steps
        return stats

    # ---- the update -------------------------------------------------------------------
    def fit_value(self, data: dict) -> float:
        n, losses = len(data['ret']), []
        for _ in range(self.cfg.epochs):
            order = self.rng.permutation(n)
            for start in range(0, n, self.cfg.minibatch_size):
                idx = order[start:start + self.cfg.minibatch_size]
                loss = 0.5 * ((self.critic(data['obs'][idx]) - data['ret'][idx]) ** 2).mean()
                self.opt.zero_grad(set_to_none=True)
                loss.backward()
                torch.nn.utils.clip_grad_norm_(self.critic.parameters(), self.cfg.max_grad_norm)
                self.opt.step()
                self.updates += 1
                losses.append(loss.item())
        return float(np.mean(losses)) if losses else float('nan')

    def update(self, segments) -> dict:
        if self.obs_rms is not None:
            # the statistics first, then the step (baselines' order): the old policy is the
            # current weights under the new statistics, its log-probabilities recomputed, so
            # the trust region bounds the whole move. Updated after the step, as PPO does,
            # the new statistics moved the policy outside the KL bound after each step.
            self.obs_rms.update(np.concatenate([seg['obs'] for _, seg in segments]))
        data = self.prepare(segments)
        if self.obs_rms is not None:
            with torch.no_grad():
                data['log_prob'] = self.actor.distribution(data['obs']).log_prob(
                    data['act']).sum(-1)
        for group in self.opt.param_groups:
            group['lr'] = self.learning_rate()
        stats = self.trust_region_step(self.policy_objective(data), data['obs'])
        self.updates += 1
        with torch.no_grad():
            stats['entropy'] = self.actor.distribution(data['obs']).entropy().sum(-1) \
                .mean().item()
        stats['value_loss'] = self.fit_value(data)
        with torch.no_grad():
            value = self.critic(data['obs'])
            var = float(data['ret'].var())
            stats['explained_variance'] = (float('nan') if var == 0 else
                                           1.0 - float((data['ret'] - value).var()) / var)
        stats['learning_rate'] = self.opt.param_groups[0]['lr']
        self.iterations += 1
        return stats
