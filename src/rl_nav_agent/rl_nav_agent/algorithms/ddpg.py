"""DDPG (Lillicrap et al. 2016): deterministic actor, one Q critic, target networks updated
by Polyak averaging, actor updated at every critic update. It is TD3's update (td3.py)
configured with one critic, no target policy smoothing and no policy delay, as
stable-baselines3 defines it. Its own defaults are the paper's learning rates (actor 1e-4,
critic 1e-3); the trainer gives both its `learning_rate`, as stable-baselines3 does and as
for TD3 and SAC (until 2026-12-22 the trainer's DDPG kept the paper's rates whatever
`learning_rate` said). Exploration noise (Gaussian, `exploration_noise`) is added by the
agent. Only `terminated` masks the bootstrap.
"""

from __future__ import annotations

import dataclasses

from rl_nav_agent.algorithms.td3 import TD3, TD3Config

DDPG_DEFAULTS = TD3Config(actor_lr=1e-4, critic_lr=1e-3, policy_noise=0.0, policy_delay=1,
                          n_critics=1)


def DDPGConfig(**fields) -> TD3Config:     # noqa: N802 (reads as the config class it is)
    """TD3Config of DDPG; fields (hidden, actor_lr, critic_lr, gamma, tau, batch_size)
    override its defaults."""
    return dataclasses.replace(DDPG_DEFAULTS, **fields)


class DDPG(TD3):
    algorithm = 'ddpg'

    def __init__(self, obs_dim: int, act_dim: int, cfg: TD3Config = DDPG_DEFAULTS,
                 seed: int = 0):
        super().__init__(obs_dim, act_dim, cfg, seed)
