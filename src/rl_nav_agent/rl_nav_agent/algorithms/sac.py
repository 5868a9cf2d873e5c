"""Soft Actor-Critic (Haarnoja et al. 2018, with the automatic temperature of the 2018
"Algorithms and Applications" paper).

- twin Q networks (evaluated as one batched network) and a Polyak-averaged target (tau);
- tanh-squashed Gaussian policy; log pi includes the tanh correction, summed over dims;
- target: y = r + gamma^m * (1 - terminated) * (min Q'(s', a') - alpha * log pi(a'|s')),
  a' ~ pi(s'), m = 1 or the steps an n-step transition sums (its `discount`, nstep.py);
  truncated transitions bootstrap (only `terminated` masks);
- temperature: minimise -log_alpha * (log pi + target_entropy), target_entropy = -dim(A);
- policy_delay: the actor and temperature are updated once per that many critic updates;
- crossq (Bhatt et al. 2024, "CrossQ"): critics with batch normalisation
  (BatchNormTwinQ) and no target network; (s, a) and (s', a' ~ pi) go through the critic
  as one batch, so that both are normalised with the same statistics, and the target uses
  its Q(s', a') without gradient; the actor's loss evaluates the critic in evaluation mode
  (running statistics); Adam's beta1 is 0.5 as in the paper. BatchRenorm's warm-up in the
  reference implementation (100k steps of plain batch normalisation) outlasts our runs, so
  this is plain batch normalisation.
- quantiles > 0: TQC (Kuznetsov et al. 2020, "Controlling Overestimation Bias with
  Truncated Mixture of Continuous Distributional Quantile Critics"): each of the two
  critics gives `quantiles` quantiles of the return (at tau_i = (i + 0.5) / quantiles);
  the target pools both critics' next-state quantiles, sorts them and drops the largest
  `quantiles_dropped` per critic (the truncation that replaces clipped double Q), and the
  critics minimise the quantile Huber loss against every kept target atom; the actor
  maximises the mean over all quantiles of both critics.
- critic_layer_norm: layer normalisation of every hidden layer of both critics (and their
  targets), before the activation, as in DroQ (Hiraoka et al. 2022) and RLPD (Ball et al.
  2023), which credit it with keeping Q from diverging at high update-to-data ratios and
  on data far from the policy's own (the demonstrations).
"""

from __future__ import annotations

import copy
from dataclasses import dataclass

import torch
from torch.nn import functional as F

from rl_nav_agent.algorithms.bc import bc_loss
from rl_nav_agent.algorithms.expert_labels import expert_label_loss
from rl_nav_agent.algorithms.networks import (BatchNormTwinQ, SquashedGaussianActor, TwinQ,
                                              adam, seeded)
from rl_nav_agent.algorithms.replay_buffer import discount_of


@dataclass(frozen=True)
class SACConfig:
    hidden: tuple = (256, 256)
    actor_lr: float = 3e-4
    critic_lr: float = 3e-4
    alpha_lr: float = 3e-4
    gamma: float = 0.99
    tau: float = 0.005
    batch_size: int = 256
    initial_alpha: float = 1.0
    autotune: bool = True
    target_entropy: float | None = None    # None: -dim(A)
    policy_delay: int = 1                  # critic updates per actor/temperature update
    crossq: bool = False                   # batch-normalised critics, no target network
    quantiles: int = 0                     # > 0: TQC, quantiles per critic
    quantiles_dropped: int = 2             # TQC: largest target atoms dropped per critic
    critic_layer_norm: bool = False        # layer normalisation in the critics' hidden layers

    def __post_init__(self):
        if self.policy_delay < 1:
            raise ValueError(f'policy_delay must be >= 1, got {self.policy_delay}')
        if self.quantiles < 0:
            raise ValueError(f'quantiles must be >= 0 (0: plain SAC), got {self.quantiles}')
        if self.quantiles and not 0 <= self.quantiles_dropped < self.quantiles:
            raise ValueError(f'quantiles_dropped must be in [0, quantiles), got '
                             f'{self.quantiles_dropped} with quantiles {self.quantiles}')
        if self.quantiles and self.crossq:
            raise ValueError('quantile critics (TQC) and crossq cannot be combined')
        if self.critic_layer_norm and self.crossq:
            raise ValueError('critic_layer_norm and crossq (batch normalisation) cannot be '
                             'combined')


def quantile_huber_loss(current: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
    """TQC's critic loss: current (n, batch, Q) quantiles at tau_i = (i + 0.5) / Q against
    every atom of target (batch, K); Huber threshold 1, the mean over all pairs."""
    q = current.shape[-1]
    tau = (torch.arange(q, dtype=current.dtype) + 0.5) / q
    delta = target[None, :, None, :] - current[..., None]         # (n, batch, Q, K)
    abs_delta = delta.abs()
    huber = torch.where(abs_delta > 1.0, abs_delta - 0.5, 0.5 * delta * delta)
    weight = torch.abs(tau[:, None] - (delta.detach() < 0).to(current.dtype))
    return (weight * huber).mean()


class SAC:
    algorithm = 'sac'

    def __init__(self, obs_dim: int, act_dim: int, cfg: SACConfig = SACConfig(), seed: int = 0):
        self.cfg, self.obs_dim, self.act_dim = cfg, obs_dim, act_dim
        self.generator = torch.Generator().manual_seed(seed)   # ours, not torch's global
        with torch.random.fork_rng(devices=[]):      # building draws from the global RNG
            self.actor = SquashedGaussianActor(obs_dim, act_dim, cfg.hidden)
            if cfg.crossq:
                self.q = BatchNormTwinQ(obs_dim, act_dim, cfg.hidden)   # Q1 and Q2, batched
            else:
                self.q = TwinQ(obs_dim, act_dim, cfg.hidden, out=max(cfg.quantiles, 1),
                               layer_norm=cfg.critic_layer_norm)
        seeded(self.generator, self.actor, self.q)
        self._q_params = list(self.q.parameters())
        self.q_target = None
        if not cfg.crossq:
            self.q_target = copy.deepcopy(self.q)
            self.q_target.requires_grad_(False)
            self._q_target_params = list(self.q_target.parameters())
        betas = (0.5, 0.999) if cfg.crossq else (0.9, 0.999)
        self.actor_opt = adam(self.actor.parameters(), cfg.actor_lr, betas=betas)
        self.critic_opt = adam(self._q_params, cfg.critic_lr, betas=betas)
        self.target_entropy = (-float(act_dim) if cfg.target_entropy is None
                               else cfg.target_entropy)
        self.log_alpha = torch.tensor(float(torch.log(torch.tensor(cfg.initial_alpha))),
                                      requires_grad=True)
        self.alpha_opt = adam([self.log_alpha], cfg.alpha_lr, betas=betas)
        self.updates = 0
        self._actor_stats = {'actor_loss': 0.0, 'alpha_loss': 0.0, 'entropy': 0.0,
                             'expert_kept': 0.0}

    @property
    def alpha(self) -> float:
        return float(self.log_alpha.detach().exp())

    def critic_target(self, batch) -> torch.Tensor:
        """(batch,) targets; with quantile critics (batch, K) target atoms."""
        with torch.no_grad():
            next_act, next_logp = self.actor.sample(batch['next_obs'], self.generator)
            alpha = self.log_alpha.exp()
            bootstrap = discount_of(batch, self.cfg.gamma) * (1.0 - batch['terminated'])
            z = self.q_target(batch['next_obs'], next_act)
            if not self.cfg.quantiles:
                return batch['rew'] + bootstrap * (z.min(dim=0).values - alpha * next_logp)
            n, rows, q = z.shape      # both critics' atoms pooled, sorted, the top dropped
            pooled = z.permute(1, 0, 2).reshape(rows, n * q).sort(dim=1).values
            kept = pooled[:, :n * (q - self.cfg.quantiles_dropped)]
            return batch['rew'][:, None] + bootstrap[:, None] * (
                kept - alpha * next_logp[:, None])

    def critic_loss(self, batch) -> tuple[torch.Tensor, torch.Tensor]:
        """(loss, Q(s, a) of both critics (2, batch); quantile critics: their means)."""
        if self.cfg.quantiles:
            z = self.q(batch['obs'], batch['act'])                  # (2, batch, Q)
            return quantile_huber_loss(z, self.critic_target(batch)), z.mean(-1).detach()
        if not self.cfg.crossq:
            target = self.critic_target(batch)
            q = self.q(batch['obs'], batch['act'])
        else:   # one batch through the batch-normalised critic: (s, a) and (s', a')
            with torch.no_grad():
                next_act, next_logp = self.actor.sample(batch['next_obs'], self.generator)
            n = len(batch['obs'])
            both = self.q(torch.cat([batch['obs'], batch['next_obs']]),
                          torch.cat([batch['act'], next_act]))
            q, q_next = both[:, :n], both[:, n:].detach().min(dim=0).values
            bootstrap = discount_of(batch, self.cfg.gamma) * (1.0 - batch['terminated'])
            target = batch['rew'] + bootstrap * (q_next - self.log_alpha.detach().exp()
                                                 * next_logp)
        return F.mse_loss(q, target.expand_as(q), reduction='none').mean(1).sum(), q

    def update(self, batch) -> dict:
        critic_loss, q = self.critic_loss(batch)
        self.critic_opt.zero_grad(set_to_none=True)
        critic_loss.backward()
        self.critic_opt.step()
        if self.updates % self.cfg.policy_delay == 0:
            self._actor_stats = self.update_actor(batch)
        if self.q_target is not None:
            with torch.no_grad():   # Polyak averaging, fused over all tensors
                torch._foreach_lerp_(self._q_target_params, self._q_params, self.cfg.tau)
        self.updates += 1
        return {'critic_loss': critic_loss.item(), **self._actor_stats, 'alpha': self.alpha,
                'q': q[0].mean().item(), 'q_std': q[0].std().item()}

    def update_actor(self, batch) -> dict:
        # policy: gradients flow through Q to the action, not into Q's weights; a
        # batch-normalised critic is read with its running statistics
        self.q.requires_grad_(False)
        self.q.eval()
        act, logp = self.actor.sample(batch['obs'], self.generator)
        q_all = self.q(batch['obs'], act)
        q_pi = (q_all.mean(dim=(0, 2)) if self.cfg.quantiles      # TQC: the mean atom
                else q_all.min(dim=0).values)
        alpha = self.log_alpha.exp().detach()
        label_loss, label_kept = expert_label_loss(self.actor, self.q, batch, q_pi)
        actor_loss = (alpha * logp - q_pi).mean() + bc_loss(self.actor, batch, q_pi) + \
            label_loss
        self.actor_opt.zero_grad(set_to_none=True)
        actor_loss.backward()
        self.actor_opt.step()
        self.q.train()
        self.q.requires_grad_(True)

        alpha_loss = torch.zeros(())
        if self.cfg.autotune:
            alpha_loss = -(self.log_alpha * (logp.detach() + self.target_entropy)).mean()
            self.alpha_opt.zero_grad(set_to_none=True)
            alpha_loss.backward()
            self.alpha_opt.step()
        return {'actor_loss': actor_loss.item(), 'alpha_loss': alpha_loss.item(),
                'entropy': -logp.mean().item(), 'expert_kept': label_kept}

    # ---- checkpoints ----------------------------------------------------------------
    def state_dict(self) -> dict:
        return {'actor': self.actor.state_dict(), 'q': self.q.state_dict(),
                **({'q_target': self.q_target.state_dict()} if self.q_target is not None
                   else {}),
                'log_alpha': self.log_alpha.detach(),
                'actor_opt': self.actor_opt.state_dict(),
                'critic_opt': self.critic_opt.state_dict(),
                'alpha_opt': self.alpha_opt.state_dict(), 'updates': self.updates}

    def load_state_dict(self, state: dict):
        saved = any(k.startswith('norms.') for k in state['q'])
        if saved != self.cfg.crossq:
            raise ValueError(f"checkpoint critics are {'CrossQ' if saved else 'plain'} ones "
                             f"(crossq {str(saved).lower()}), this SAC has crossq "
                             f'{str(self.cfg.crossq).lower()}')
        normed = any(k.startswith('norm_gains.') for k in state['q'])
        if normed != self.cfg.critic_layer_norm:
            raise ValueError(f"checkpoint critics are {'' if normed else 'not '}layer-"
                             f'normalised (critic_layer_norm {str(normed).lower()}), this '
                             f'SAC has critic_layer_norm '
                             f'{str(self.cfg.critic_layer_norm).lower()}')
        width = state['q']['weights.' + str(len(self.q.weights) - 1)].shape[-1]
        if width != self.q.out:
            raise ValueError(f'checkpoint critics give {width} value(s) per action (quantiles '
                             f'{width if width > 1 else 0}), this SAC has quantiles '
                             f'{self.cfg.quantiles}')
        for name in ('actor', 'q') + (('q_target',) if self.q_target is not None else ()):
            getattr(self, name).load_state_dict(state[name])
        with torch.no_grad():
            self.log_alpha.copy_(state['log_alpha'])
        for name in ('actor_opt', 'critic_opt', 'alpha_opt'):
            getattr(self, name).load_state_dict(state[name])
        self.updates = int(state['updates'])
