"""The agent's current policy: inference (stochastic or deterministic) and its version.

Version 0 means no weights have arrived yet: actions are uniform random in [-1, 1], as
off-policy learners want for their first `learning_starts` steps.
"""

from __future__ import annotations

import math

import numpy as np
import torch

from rl_nav_agent.core.weights import PolicyBundle, WeightsError, import_actor


class Policy:
    def __init__(self, obs_dim: int, act_dim: int, seed: int = 0):
        self.obs_dim, self.act_dim = obs_dim, act_dim
        self.version = 0
        self.layout = ''          # ObservationConfig.layout this policy's user builds
        self.algorithm = 'random'
        self.actor = None
        self.mean = self.std = None
        self.clip = 10.0
        self.rng = np.random.default_rng(seed)
        self.generator = torch.Generator().manual_seed(seed)

    def load(self, bundle: PolicyBundle):
        """Swap in new weights (WeightsError leaves the current policy in place)."""
        if self.layout and bundle.observation_layout and bundle.observation_layout != self.layout:
            raise WeightsError(f'policy was trained on observation layout '
                               f'{bundle.observation_layout!r}, this agent builds {self.layout!r} '
                               '(sectors, ranges, field of view, time feature differ)')
        actor = import_actor(bundle, self.obs_dim, self.act_dim)
        self.actor = actor
        if bundle.obs_mean is not None and len(bundle.obs_mean):
            self.mean = np.asarray(bundle.obs_mean, np.float32)
            self.std = np.sqrt(np.asarray(bundle.obs_var, np.float32) + 1e-8)
            self.clip = float(bundle.obs_clip)
        else:
            self.mean = self.std = None
        self.version, self.algorithm = int(bundle.version), bundle.algorithm

    def normalise(self, obs: np.ndarray) -> np.ndarray:
        if self.mean is None:
            return obs
        return np.clip((obs - self.mean) / self.std, -self.clip, self.clip).astype(np.float32)

    @torch.no_grad()
    def act_batch(self, obs: np.ndarray, deterministic: bool = False):
        """act() for a batch (N, obs_dim) in one forward pass: (actions, log-probs, raw)."""
        obs = np.asarray(obs, np.float32).reshape(-1, self.obs_dim)
        n = len(obs)
        if self.actor is None:
            a = self.rng.uniform(-1.0, 1.0, (n, self.act_dim)).astype(np.float32)
            return a, np.full(n, -self.act_dim * math.log(2.0)), a
        x = torch.from_numpy(self.normalise(obs))
        kind = self.actor.kind
        if deterministic:
            a = self.actor.deterministic(x).numpy()
            return a, np.full(n, math.nan), a
        if kind == 'squashed_gaussian':
            a, logp = self.actor.sample(x, self.generator)
            return a.numpy(), logp.numpy(), a.numpy()
        if kind == 'gaussian':
            raw, logp = self.actor.sample(x, self.generator)
            return np.clip(raw.numpy(), -1.0, 1.0), logp.numpy(), raw.numpy()
        a = self.actor(x).numpy()
        return a, np.full(n, math.nan), a

    @torch.no_grad()
    def act(self, obs: np.ndarray, deterministic: bool = False):
        """(action in [-1, 1]^act_dim for the task, log-prob or NaN, raw action sample)."""
        if self.actor is None:
            a = self.rng.uniform(-1.0, 1.0, self.act_dim).astype(np.float32)
            return a, float(-self.act_dim * math.log(2.0)), a
        x = torch.from_numpy(self.normalise(np.asarray(obs, np.float32)))[None]
        kind = self.actor.kind
        if deterministic:
            a = self.actor.deterministic(x)[0].numpy()
            return a, math.nan, a
        if kind == 'squashed_gaussian':
            a, logp = self.actor.sample(x, self.generator)
            return a[0].numpy(), float(logp[0]), a[0].numpy()
        if kind == 'gaussian':
            raw, logp = self.actor.sample(x, self.generator)
            return np.clip(raw[0].numpy(), -1.0, 1.0), float(logp[0]), raw[0].numpy()
        a = self.actor(x)[0].numpy()       # deterministic actor: exploration noise is added
        return a, math.nan, a              # by the caller (TD3 / DDPG)
