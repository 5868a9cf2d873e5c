"""The agent's current policy: inference (stochastic or deterministic) and its version.

Version 0 means no weights have arrived yet: actions are uniform random in [-1, 1], as
off-policy learners want for their first `learning_starts` steps.
"""

from __future__ import annotations

import math

import numpy as np

from rl_nav_agent.core.numpy_actor import NumpyActor
from rl_nav_agent.core.weights import PolicyBundle, WeightsError, import_actor

BACKENDS = ('torch', 'numpy')


class Policy:
    """backend 'torch': the actor as its torch module (training in one process, where
    torch is loaded anyway; samples from a seeded torch.Generator); 'numpy': NumpyActor
    (agent_node and the ROS evaluation: no torch import; samples from a seeded NumPy
    generator). The same weights give the same deterministic actions either way (to float
    rounding); the samples differ as their random streams do."""

    def __init__(self, obs_dim: int, act_dim: int, seed: int = 0, backend: str = 'torch'):
        if backend not in BACKENDS:
            raise ValueError(f'policy backend must be one of {BACKENDS}, got {backend!r}')
        self.obs_dim, self.act_dim = obs_dim, act_dim
        self.backend = backend
        self.version = 0
        self.layout = ''          # ObservationConfig.layout this policy's user builds
        self.algorithm = 'random'
        self.actor = self.bundle = None
        self.mean = self.std = None
        self.clip = 10.0
        self.rng = np.random.default_rng(seed)
        if backend == 'torch':
            import torch
            self.generator = torch.Generator().manual_seed(seed)
        else:
            self.generator = np.random.default_rng([seed, 1])    # samples of the actor

    def load(self, bundle: PolicyBundle):
        """Swap in new weights (WeightsError leaves the current policy in place)."""
        if self.layout and bundle.observation_layout and bundle.observation_layout != self.layout:
            raise WeightsError(f'policy was trained on observation layout '
                               f'{bundle.observation_layout!r}, this agent builds {self.layout!r} '
                               '(sectors, ranges, field of view, time feature differ)')
        if self.backend == 'torch':
            actor = import_actor(bundle, self.obs_dim, self.act_dim)
        else:
            actor = NumpyActor.from_bundle(bundle, self.obs_dim, self.act_dim)
        self.actor, self.bundle = actor, bundle     # the bundle: to save what acts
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

    def act_batch(self, obs: np.ndarray, deterministic: bool = False):
        """act() for a batch (N, obs_dim) in one forward pass: (actions, log-probs, raw)."""
        obs = np.asarray(obs, np.float32).reshape(-1, self.obs_dim)
        n = len(obs)
        if self.actor is None:
            a = self.rng.uniform(-1.0, 1.0, (n, self.act_dim)).astype(np.float32)
            return a, np.full(n, -self.act_dim * math.log(2.0)), a
        x = self.normalise(obs)
        a, logp, raw = (self._torch_act if self.backend == 'torch' else self._numpy_act)(
            x, deterministic)
        return a, (np.full(n, math.nan) if logp is None else logp), raw

    def step(self, obs: np.ndarray, training: bool, noise: float = 0.0, rng=None):
        """The rollout step every loop takes, agent_node's and the in-process trainer's
        (rl_nav_tools/learning/core_training.py): for a batch (N, obs_dim), (actions to
        execute in [-1, 1], log-probs, the actions the transitions record). Training: the
        policy's sample, and for deterministic actors (TD3, DDPG) their action plus Gaussian
        noise of std `noise` drawn from `rng`, clipped (what is executed is then what is
        recorded); not training: the mean action."""
        actions, log_probs, raws = self.act_batch(obs, deterministic=not training)
        if training and self.actor is not None and self.actor.kind == 'deterministic':
            raws = np.clip(raws + rng.normal(0.0, noise, raws.shape), -1.0, 1.0
                           ).astype(np.float32)
            actions = raws
        return actions, log_probs, raws

    def act(self, obs: np.ndarray, deterministic: bool = False):
        """(action in [-1, 1]^act_dim for the task, log-prob or NaN, raw action sample)."""
        if self.actor is None:
            a = self.rng.uniform(-1.0, 1.0, self.act_dim).astype(np.float32)
            return a, float(-self.act_dim * math.log(2.0)), a
        x = self.normalise(np.asarray(obs, np.float32))[None]
        a, logp, raw = (self._torch_act if self.backend == 'torch' else self._numpy_act)(
            x, deterministic)
        return a[0], (math.nan if logp is None else float(logp[0])), raw[0]

    def _numpy_act(self, x: np.ndarray, deterministic: bool):
        """(actions, log-probs or None, raw) of a batch with the NumPy actor."""
        kind = self.actor.kind
        if deterministic or kind == 'deterministic':   # TD3 / DDPG: the caller adds noise
            a = self.actor.deterministic(x).astype(np.float32)
            return a, None, a
        sample, logp = self.actor.sample(x, self.generator)
        sample = sample.astype(np.float32)
        if kind == 'gaussian':
            return np.clip(sample, -1.0, 1.0), logp, sample
        return sample, logp, sample

    def _torch_act(self, x: np.ndarray, deterministic: bool):
        """The same with the torch module."""
        import torch
        with torch.no_grad():
            t = torch.from_numpy(x)
            kind = self.actor.kind
            if deterministic:
                a = self.actor.deterministic(t).numpy()
                return a, None, a
            if kind == 'squashed_gaussian':
                a, logp = self.actor.sample(t, self.generator)
                return a.numpy(), logp.numpy(), a.numpy()
            if kind == 'gaussian':
                raw, logp = self.actor.sample(t, self.generator)
                return np.clip(raw.numpy(), -1.0, 1.0), logp.numpy(), raw.numpy()
            a = self.actor(t).numpy()      # deterministic actor: exploration noise is added
            return a, None, a              # by the caller (TD3 / DDPG)
