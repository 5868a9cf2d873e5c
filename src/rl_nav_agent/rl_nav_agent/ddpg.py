"""DDPG (Lillicrap et al. 2016): deterministic actor, one Q critic, target networks
updated by Polyak averaging. Exploration noise (Gaussian, `exploration_noise`) is added by
the agent. Only `terminated` masks the bootstrap.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass

import torch
from torch.nn import functional as F

from rl_nav_agent.networks import DeterministicActor, QNetwork


@dataclass(frozen=True)
class DDPGConfig:
    hidden: tuple = (256, 256)
    actor_lr: float = 1e-4
    critic_lr: float = 1e-3
    gamma: float = 0.99
    tau: float = 0.005
    batch_size: int = 256


class DDPG:
    algorithm = 'ddpg'
    off_policy = True

    def __init__(self, obs_dim: int, act_dim: int, cfg: DDPGConfig = DDPGConfig(),
                 seed: int = 0):
        torch.manual_seed(seed)
        self.cfg = cfg
        self.actor = DeterministicActor(obs_dim, act_dim, cfg.hidden)
        self.actor_target = copy.deepcopy(self.actor).requires_grad_(False)
        self.q = QNetwork(obs_dim, act_dim, cfg.hidden)
        self.q_target = copy.deepcopy(self.q).requires_grad_(False)
        self.actor_opt = torch.optim.Adam(self.actor.parameters(), lr=cfg.actor_lr,
                                          foreach=True)
        self.critic_opt = torch.optim.Adam(self.q.parameters(), lr=cfg.critic_lr, foreach=True)
        self.updates = 0

    def critic_target(self, batch) -> torch.Tensor:
        with torch.no_grad():
            q_next = self.q_target(batch['next_obs'], self.actor_target(batch['next_obs']))
            return batch['rew'] + self.cfg.gamma * (1.0 - batch['terminated']) * q_next

    def update(self, batch) -> dict:
        target = self.critic_target(batch)
        q = self.q(batch['obs'], batch['act'])
        critic_loss = F.mse_loss(q, target)
        self.critic_opt.zero_grad(set_to_none=True)
        critic_loss.backward()
        self.critic_opt.step()
        self.q.requires_grad_(False)
        actor_loss = -self.q(batch['obs'], self.actor(batch['obs'])).mean()
        self.actor_opt.zero_grad(set_to_none=True)
        actor_loss.backward()
        self.actor_opt.step()
        self.q.requires_grad_(True)
        with torch.no_grad():
            torch._foreach_lerp_(list(self.q_target.parameters()), list(self.q.parameters()),
                                 self.cfg.tau)
            torch._foreach_lerp_(list(self.actor_target.parameters()),
                                 list(self.actor.parameters()), self.cfg.tau)
        self.updates += 1
        return {'critic_loss': critic_loss.item(), 'actor_loss': actor_loss.item(),
                'q': q.mean().item()}

    def state_dict(self) -> dict:
        return {'actor': self.actor.state_dict(), 'actor_target': self.actor_target.state_dict(),
                'q': self.q.state_dict(), 'q_target': self.q_target.state_dict(),
                'actor_opt': self.actor_opt.state_dict(),
                'critic_opt': self.critic_opt.state_dict(), 'updates': self.updates}

    def load_state_dict(self, state: dict):
        for name in ('actor', 'actor_target', 'q', 'q_target', 'actor_opt', 'critic_opt'):
            getattr(self, name).load_state_dict(state[name])
        self.updates = int(state['updates'])
