"""DDPG (Lillicrap et al. 2016): deterministic actor, one Q critic, target networks updated
by Polyak averaging, actor updated at every critic update. It is TD3's update (td3.py)
configured with one critic, no target policy smoothing and no policy delay, as
stable-baselines3 defines it. Exploration noise (Gaussian, `exploration_noise`) is added
by the agent. Only `terminated` masks the bootstrap.
"""

from __future__ import annotations

from dataclasses import dataclass

from rl_nav_agent.algorithms.td3 import TD3, TD3Config


@dataclass(frozen=True)
class DDPGConfig:
    hidden: tuple = (256, 256)
    actor_lr: float = 1e-4
    critic_lr: float = 1e-3
    gamma: float = 0.99
    tau: float = 0.005
    batch_size: int = 256

    def as_td3(self) -> TD3Config:
        return TD3Config(hidden=self.hidden, actor_lr=self.actor_lr, critic_lr=self.critic_lr,
                         gamma=self.gamma, tau=self.tau, batch_size=self.batch_size,
                         policy_noise=0.0, policy_delay=1, n_critics=1)


class DDPG(TD3):
    algorithm = 'ddpg'

    def __init__(self, obs_dim: int, act_dim: int, cfg: DDPGConfig = DDPGConfig(),
                 seed: int = 0):
        super().__init__(obs_dim, act_dim, cfg.as_td3(), seed)
