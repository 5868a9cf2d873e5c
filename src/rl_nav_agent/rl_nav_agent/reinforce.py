"""REINFORCE with a learned baseline (Williams 1992; Sutton & Barto 13.4): the policy
gradient with Monte-Carlo returns G_t minus V(s_t). Returns come from GAE with lambda = 1,
which is G_t - V(s_t) exactly within an episode (bootstrapped only where a rollout or a
time limit cuts it)."""

from __future__ import annotations

import dataclasses

import numpy as np

from rl_nav_agent.policy_gradient import PGConfig, PolicyGradient


class Reinforce(PolicyGradient):
    algorithm = 'reinforce'

    def __init__(self, obs_dim: int, act_dim: int, cfg: PGConfig = PGConfig(), seed: int = 0):
        super().__init__(obs_dim, act_dim, dataclasses.replace(cfg, gae_lambda=1.0), seed)

    def passes(self, n: int):
        yield np.arange(n)

    def loss(self, mb):
        logp, value, entropy = self.value_and_entropy(mb)
        policy_loss = -(logp * mb['adv']).mean()
        value_loss = 0.5 * ((value - mb['ret']) ** 2).mean()
        loss = policy_loss + self.cfg.vf_coef * value_loss - self.cfg.ent_coef * entropy
        return loss, {'policy_loss': policy_loss.item(), 'value_loss': value_loss.item(),
                      'entropy': entropy.item()}
