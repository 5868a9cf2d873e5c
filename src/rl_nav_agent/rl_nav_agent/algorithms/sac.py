"""Soft Actor-Critic (Haarnoja et al. 2018, with the automatic temperature of the 2018
"Algorithms and Applications" paper).

- twin Q networks (evaluated as one batched network) and a Polyak-averaged target (tau);
- tanh-squashed Gaussian policy; log pi includes the tanh correction, summed over dims;
- target: y = r + gamma^m * (1 - terminated) * (min Q'(s', a') - alpha * log pi(a'|s')),
  a' ~ pi(s'), m = 1 or the steps an n-step transition sums (its `discount`, nstep.py);
  truncated transitions bootstrap (only `terminated` masks);
- actor: minimise alpha * log pi(a|s) - min Q(s, a), a ~ pi(s) (reparameterised);
- temperature: minimise -log_alpha * (log pi + target_entropy), target_entropy = -dim(A).
"""

from __future__ import annotations

import copy
from dataclasses import dataclass

import torch
from torch.nn import functional as F

from rl_nav_agent.algorithms.networks import SquashedGaussianActor, TwinQ, adam, seeded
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


class SAC:
    algorithm = 'sac'

    def __init__(self, obs_dim: int, act_dim: int, cfg: SACConfig = SACConfig(), seed: int = 0):
        self.cfg, self.obs_dim, self.act_dim = cfg, obs_dim, act_dim
        self.generator = torch.Generator().manual_seed(seed)   # ours, not torch's global
        with torch.random.fork_rng(devices=[]):      # building draws from the global RNG
            self.actor = SquashedGaussianActor(obs_dim, act_dim, cfg.hidden)
            self.q = TwinQ(obs_dim, act_dim, cfg.hidden)       # Q1 and Q2, batched
        seeded(self.generator, self.actor, self.q)
        self._q_params = list(self.q.parameters())
        self.q_target = copy.deepcopy(self.q)
        self.q_target.requires_grad_(False)
        self._q_target_params = list(self.q_target.parameters())
        self.actor_opt = adam(self.actor.parameters(), cfg.actor_lr)
        self.critic_opt = adam(self._q_params, cfg.critic_lr)
        self.target_entropy = (-float(act_dim) if cfg.target_entropy is None
                               else cfg.target_entropy)
        self.log_alpha = torch.tensor(float(torch.log(torch.tensor(cfg.initial_alpha))),
                                      requires_grad=True)
        self.alpha_opt = adam([self.log_alpha], cfg.alpha_lr)
        self.updates = 0

    @property
    def alpha(self) -> float:
        return float(self.log_alpha.detach().exp())

    def critic_target(self, batch) -> torch.Tensor:
        """(batch,) targets."""
        with torch.no_grad():
            next_act, next_logp = self.actor.sample(batch['next_obs'], self.generator)
            alpha = self.log_alpha.exp()
            bootstrap = discount_of(batch, self.cfg.gamma) * (1.0 - batch['terminated'])
            z = self.q_target(batch['next_obs'], next_act)
            return batch['rew'] + bootstrap * (z.min(dim=0).values - alpha * next_logp)

    def critic_loss(self, batch) -> tuple[torch.Tensor, torch.Tensor]:
        """(loss, Q(s, a) of both critics (2, batch))."""
        target = self.critic_target(batch)
        q = self.q(batch['obs'], batch['act'])
        return F.mse_loss(q, target.expand_as(q), reduction='none').mean(1).sum(), q

    def update(self, batch) -> dict:
        critic_loss, q = self.critic_loss(batch)
        self.critic_opt.zero_grad(set_to_none=True)
        critic_loss.backward()
        self.critic_opt.step()
        actor_stats = self.update_actor(batch)
        with torch.no_grad():   # Polyak averaging, fused over all tensors
            torch._foreach_lerp_(self._q_target_params, self._q_params, self.cfg.tau)
        self.updates += 1
        return {'critic_loss': critic_loss.item(), **actor_stats, 'alpha': self.alpha,
                'q': q[0].mean().item(), 'q_std': q[0].std().item()}

    def update_actor(self, batch) -> dict:
        # policy: gradients flow through Q to the action, not into Q's weights
        self.q.requires_grad_(False)
        act, logp = self.actor.sample(batch['obs'], self.generator)
        q_pi = self.q(batch['obs'], act).min(dim=0).values
        alpha = self.log_alpha.exp().detach()
        actor_loss = (alpha * logp - q_pi).mean()
        self.actor_opt.zero_grad(set_to_none=True)
        actor_loss.backward()
        self.actor_opt.step()
        self.q.requires_grad_(True)

        alpha_loss = torch.zeros(())
        if self.cfg.autotune:
            alpha_loss = -(self.log_alpha * (logp.detach() + self.target_entropy)).mean()
            self.alpha_opt.zero_grad(set_to_none=True)
            alpha_loss.backward()
            self.alpha_opt.step()
        return {'actor_loss': actor_loss.item(), 'alpha_loss': alpha_loss.item(),
                'entropy': -logp.mean().item()}

    # ---- checkpoints ----------------------------------------------------------------
    def state_dict(self) -> dict:
        return {'actor': self.actor.state_dict(), 'q': self.q.state_dict(),
                'q_target': self.q_target.state_dict(),
                'log_alpha': self.log_alpha.detach(),
                'actor_opt': self.actor_opt.state_dict(),
                'critic_opt': self.critic_opt.state_dict(),
                'alpha_opt': self.alpha_opt.state_dict(), 'updates': self.updates}

    def load_state_dict(self, state: dict):
        for name in ('actor', 'q', 'q_target'):
            getattr(self, name).load_state_dict(state[name])
        with torch.no_grad():
            self.log_alpha.copy_(state['log_alpha'])
        for name in ('actor_opt', 'critic_opt', 'alpha_opt'):
            getattr(self, name).load_state_dict(state[name])
        self.updates = int(state['updates'])
