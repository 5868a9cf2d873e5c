"""An actor's inference in NumPy: the functions of algorithms/networks.py's three actors
(SAC's squashed Gaussian, TD3/DDPG's deterministic, the policy-gradient Gaussian) on
checked PolicyWeights, without torch. agent_node acts with it, so a robot's computer
needs NumPy only, and the node starts without torch's import (about 2 s of CPU).

src/rl_nav_agent/test/test_numpy_actor.py checks it against the torch modules, kind by kind, for
the deterministic action and for the sample and log-probability of the same noise.
"""

from __future__ import annotations

import math

import numpy as np

from rl_nav_agent.core.network_spec import LOG_STD_MAX, LOG_STD_MIN, NetworkSpec
from rl_nav_agent.core.weights import PolicyBundle, check_bundle

HALF_LOG_2PI = 0.5 * math.log(2.0 * math.pi)


def _relu(x):
    return np.maximum(x, 0.0)


ACTIVATIONS = {'relu': _relu, 'tanh': np.tanh}


class NumpyActor:
    def __init__(self, spec: NetworkSpec, tensors: dict):
        self.kind, self.act_dim = spec.kind, spec.act_dim
        layers = len(spec.hidden) + 1
        # x @ W.T + b, with W.T kept contiguous for the product
        self.weights = [np.ascontiguousarray(np.asarray(tensors[f'net.{2 * i}.weight'],
                                                        np.float32).T) for i in range(layers)]
        self.biases = [np.asarray(tensors[f'net.{2 * i}.bias'], np.float32)
                       for i in range(layers)]
        self.activation = ACTIVATIONS[spec.activation]
        self.log_std = (np.asarray(tensors['log_std'], np.float32)
                        if spec.kind == 'gaussian' else None)

    @classmethod
    def from_bundle(cls, bundle: PolicyBundle, expected_obs_dim: int | None = None,
                    expected_act_dim: int | None = None) -> 'NumpyActor':
        """WeightsError (weights.check_bundle) if the bundle cannot be used."""
        return cls(check_bundle(bundle, expected_obs_dim, expected_act_dim), bundle.tensors)

    def net(self, x: np.ndarray) -> np.ndarray:
        last = len(self.weights) - 1
        for i, (w, b) in enumerate(zip(self.weights, self.biases)):
            x = x @ w + b
            if i < last:
                x = self.activation(x)
        return x

    def mean_log_std(self, x: np.ndarray):
        """(mean, log_std) of the action distribution (before SAC's tanh)."""
        out = self.net(x)
        if self.kind == 'squashed_gaussian':
            mean, raw = out[..., :self.act_dim], out[..., self.act_dim:]
            return mean, LOG_STD_MIN + 0.5 * (LOG_STD_MAX - LOG_STD_MIN) * (np.tanh(raw) + 1)
        if self.kind == 'gaussian':
            return out, np.broadcast_to(self.log_std, out.shape)
        return out, None

    def deterministic(self, x: np.ndarray) -> np.ndarray:
        mean, _ = self.mean_log_std(x)
        if self.kind == 'gaussian':
            return np.clip(mean, -1.0, 1.0)
        return np.tanh(mean)                 # squashed Gaussian's mean, TD3's action

    def sample_with(self, x: np.ndarray, noise: np.ndarray):
        """(sample, log-probability summed over dims) for standard normal `noise`: SAC's
        tanh(mean + std * noise) with the tanh correction; the Gaussian's unsquashed
        mean + std * noise. Not for the deterministic actor (its noise is the caller's)."""
        mean, log_std = self.mean_log_std(x)
        if log_std is None:
            raise ValueError('a deterministic actor has no distribution to sample')
        u = mean + np.exp(log_std) * noise
        logp = (-0.5 * noise ** 2 - log_std - HALF_LOG_2PI).sum(-1)
        if self.kind == 'gaussian':
            return u, logp
        # log |d tanh(u) / du| = 2 (log 2 - u - softplus(-2u)), as networks.tanh_log_det
        logp = logp - (2.0 * (math.log(2.0) - u - np.logaddexp(0.0, -2.0 * u))).sum(-1)
        return np.tanh(u), logp

    def sample(self, x: np.ndarray, rng: np.random.Generator):
        return self.sample_with(x, rng.standard_normal(
            (*x.shape[:-1], self.act_dim)).astype(np.float32))
