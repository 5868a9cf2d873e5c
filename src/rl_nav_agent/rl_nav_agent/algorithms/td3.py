"""TD3 (Fujimoto et al. 2018): DDPG with three fixes, and DDPG itself as its configuration.

- clipped double Q: the target uses min(Q1', Q2') (`n_critics` 2);
- target policy smoothing: a' = clip(mu'(s') + clip(N(0, sigma), -c, c), -1, 1);
- delayed policy (and target) updates, every `policy_delay` critic updates.
DDPG (ddpg.py) is this update with one critic, no target smoothing and no delay, as in
stable-baselines3. Only `terminated` masks the bootstrap; truncated transitions bootstrap:
  y = r + gamma * (1 - terminated) * min_i Q_i'(s', a').
"""

from __future__ import annotations

import copy
from dataclasses import dataclass

import torch
from torch.nn import functional as F

from rl_nav_agent.algorithms.networks import DeterministicActor, TwinQ, adam, seeded
from rl_nav_agent.algorithms.replay_buffer import discount_of


@dataclass(frozen=True)
class TD3Config:
    hidden: tuple = (256, 256)
    actor_lr: float = 3e-4
    critic_lr: float = 3e-4
    gamma: float = 0.99
    tau: float = 0.005
    batch_size: int = 256
    policy_noise: float = 0.2      # target smoothing noise std (0: none)
    noise_clip: float = 0.5
    policy_delay: int = 2          # critic updates per actor (and target) update
    n_critics: int = 2             # the target takes the minimum over them


class TD3:
    algorithm = 'td3'

    def __init__(self, obs_dim: int, act_dim: int, cfg: TD3Config = TD3Config(), seed: int = 0):
        self.cfg = cfg
        self.generator = torch.Generator().manual_seed(seed)
        with torch.random.fork_rng(devices=[]):      # building draws from the global RNG
            self.actor = DeterministicActor(obs_dim, act_dim, cfg.hidden)
            self.q = TwinQ(obs_dim, act_dim, cfg.hidden, n=cfg.n_critics)
        seeded(self.generator, self.actor, self.q)
        self.actor_target = copy.deepcopy(self.actor).requires_grad_(False)
        self.q_target = copy.deepcopy(self.q).requires_grad_(False)
        self.actor_opt = adam(self.actor.parameters(), cfg.actor_lr)
        self.critic_opt = adam(self.q.parameters(), cfg.critic_lr)
        self.updates = 0
        self._actor_loss = 0.0

    def critic_target(self, batch) -> torch.Tensor:
        with torch.no_grad():
            next_act = self.actor_target(batch['next_obs'])
            if self.cfg.policy_noise > 0:
                noise = (torch.randn(next_act.shape, generator=self.generator)
                         * self.cfg.policy_noise).clamp(-self.cfg.noise_clip,
                                                        self.cfg.noise_clip)
                next_act = (next_act + noise).clamp(-1.0, 1.0)
            q_next = self.q_target(batch['next_obs'], next_act).min(dim=0).values
            bootstrap = discount_of(batch, self.cfg.gamma) * (1.0 - batch['terminated'])
            return batch['rew'] + bootstrap * q_next

    def update(self, batch) -> dict:
        target = self.critic_target(batch)
        q = self.q(batch['obs'], batch['act'])                 # (n_critics, batch)
        critic_loss = F.mse_loss(q, target.expand_as(q), reduction='none').mean(1).sum()
        self.critic_opt.zero_grad(set_to_none=True)
        critic_loss.backward()
        self.critic_opt.step()
        self.updates += 1
        if self.updates % self.cfg.policy_delay == 0:
            self.q.requires_grad_(False)
            q_pi = self.q(batch['obs'], self.actor(batch['obs']))[0]
            actor_loss = -q_pi.mean()
            self.actor_opt.zero_grad(set_to_none=True)
            actor_loss.backward()
            self.actor_opt.step()
            self.q.requires_grad_(True)
            self._actor_loss = actor_loss.item()
            with torch.no_grad():
                torch._foreach_lerp_(list(self.q_target.parameters()),
                                     list(self.q.parameters()), self.cfg.tau)
                torch._foreach_lerp_(list(self.actor_target.parameters()),
                                     list(self.actor.parameters()), self.cfg.tau)
        return {'critic_loss': critic_loss.item(), 'actor_loss': self._actor_loss,
                'q': q[0].mean().item(), 'q_std': q[0].std().item()}

    def state_dict(self) -> dict:
        return {'actor': self.actor.state_dict(), 'actor_target': self.actor_target.state_dict(),
                'q': self.q.state_dict(), 'q_target': self.q_target.state_dict(),
                'actor_opt': self.actor_opt.state_dict(),
                'critic_opt': self.critic_opt.state_dict(), 'updates': self.updates}

    def load_state_dict(self, state: dict):
        for name in ('actor', 'actor_target', 'q', 'q_target', 'actor_opt', 'critic_opt'):
            getattr(self, name).load_state_dict(state[name])
        self.updates = int(state['updates'])
