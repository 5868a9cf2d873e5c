"""REINFORCE with a learned baseline (Williams 1992; Sutton & Barto 13.4): the policy
gradient with Monte-Carlo returns G_t minus V(s_t). Returns come from GAE with lambda = 1,
which is G_t - V(s_t) exactly within an episode (bootstrapped only where a rollout or a
time limit cuts it). Otherwise A2C's single-step update."""

from __future__ import annotations

import dataclasses

from rl_nav_agent.algorithms.a2c import A2C
from rl_nav_agent.algorithms.policy_gradient import PGConfig


class Reinforce(A2C):
    algorithm = 'reinforce'

    def __init__(self, obs_dim: int, act_dim: int, cfg: PGConfig = PGConfig(), seed: int = 0):
        super().__init__(obs_dim, act_dim, dataclasses.replace(cfg, gae_lambda=1.0), seed)
