"""Policy and value networks shared by the algorithms, and building an actor from its
JSON description (the `network` field of rl_nav_msgs/PolicyWeights)."""

from __future__ import annotations

import json
import math

import torch
from torch import nn
from torch.nn import functional as F

from rl_nav_agent.core.network_spec import LOG_STD_MAX, LOG_STD_MIN, parse_network

ACTIVATIONS = {'relu': nn.ReLU, 'tanh': nn.Tanh}


def adam(params, lr: float, eps: float = 1e-8, betas=(0.9, 0.999)) -> torch.optim.Adam:
    """Adam with the fused kernel (one pass over all tensors): on this CPU a step costs
    about a third of the foreach implementation's (benchmarks/bench_update.py --adam)."""
    return torch.optim.Adam(params, lr=lr, eps=eps, betas=betas, fused=True)


def mlp(in_dim: int, out_dim: int, hidden, activation: str = 'relu') -> nn.Sequential:
    layers, last = [], in_dim
    for width in hidden:
        layers += [nn.Linear(last, width), ACTIVATIONS[activation]()]
        last = width
    layers.append(nn.Linear(last, out_dim))
    return nn.Sequential(*layers)


class SquashedGaussianActor(nn.Module):
    """SAC's policy: a = tanh(u), u ~ N(mu(s), sigma(s)), with the tanh log-prob correction."""

    kind = 'squashed_gaussian'

    def __init__(self, obs_dim, act_dim, hidden=(256, 256), activation='relu'):
        super().__init__()
        self.net = mlp(obs_dim, 2 * act_dim, hidden, activation)
        self.act_dim = act_dim

    def forward(self, obs):
        mean, log_std = self.net(obs).chunk(2, dim=-1)
        # soft clamp into [LOG_STD_MIN, LOG_STD_MAX] (keeps gradients)
        log_std = LOG_STD_MIN + 0.5 * (LOG_STD_MAX - LOG_STD_MIN) * (torch.tanh(log_std) + 1)
        return mean, log_std

    def sample(self, obs, generator: torch.Generator | None = None):
        """Reparameterised action in (-1, 1) and its log-probability (summed over dims)."""
        mean, log_std = self(obs)
        std = log_std.exp()
        u = mean + std * torch.randn(mean.shape, generator=generator)
        log_prob = gaussian_log_prob(u, mean, log_std) - tanh_log_det(u)
        return torch.tanh(u), log_prob

    def deterministic(self, obs):
        return torch.tanh(self(obs)[0])


class DeterministicActor(nn.Module):
    """TD3 / DDPG policy: a = tanh(mu(s))."""

    kind = 'deterministic'

    def __init__(self, obs_dim, act_dim, hidden=(256, 256), activation='relu'):
        super().__init__()
        self.net = mlp(obs_dim, act_dim, hidden, activation)
        self.act_dim = act_dim

    def forward(self, obs):
        return torch.tanh(self.net(obs))

    def deterministic(self, obs):
        return self(obs)


class GaussianActor(nn.Module):
    """PPO / A2C / REINFORCE policy: N(mu(s), exp(log_std)), state-independent log_std.
    Samples are not squashed; the task clips them to [-1, 1] when mapping to commands."""

    kind = 'gaussian'

    def __init__(self, obs_dim, act_dim, hidden=(64, 64), activation='tanh'):
        super().__init__()
        self.net = mlp(obs_dim, act_dim, hidden, activation)
        self.log_std = nn.Parameter(torch.full((act_dim,), -0.5))
        self.act_dim = act_dim

    def forward(self, obs):
        mean = self.net(obs)
        return mean, self.log_std.expand_as(mean)

    def distribution(self, obs):
        mean, log_std = self(obs)
        return torch.distributions.Normal(mean, log_std.exp())

    def sample(self, obs, generator: torch.Generator | None = None):
        """An unsquashed action and its log-probability (summed over dims)."""
        dist = self.distribution(obs)
        raw = dist.mean + dist.stddev * torch.randn(dist.mean.shape, generator=generator)
        return raw, dist.log_prob(raw).sum(-1)

    def deterministic(self, obs):
        return torch.clamp(self(obs)[0], -1.0, 1.0)


def seeded(generator: torch.Generator, *modules: nn.Module):
    """Initialise the modules' weights from generator, as PyTorch's defaults do
    (U(-1/sqrt(fan_in), 1/sqrt(fan_in)) for the weights and biases of nn.Linear and of
    TwinQ's stacked layers): reproducible from a seed without touching torch's global
    random state."""
    with torch.no_grad():
        for module in modules:
            for m in module.modules():
                if isinstance(m, nn.Linear):
                    bound = 1.0 / math.sqrt(m.in_features)
                    m.weight.uniform_(-bound, bound, generator=generator)
                    m.bias.uniform_(-bound, bound, generator=generator)
                elif isinstance(m, TwinQ):
                    for w, b in zip(m.weights, m.biases):
                        bound = 1.0 / math.sqrt(w.shape[1])
                        w.uniform_(-bound, bound, generator=generator)
                        b.uniform_(-bound, bound, generator=generator)
    return modules[0] if len(modules) == 1 else modules


def gaussian_log_prob(x, mean, log_std):
    """log N(x; mean, exp(log_std)) summed over the last dimension."""
    return (-0.5 * ((x - mean) / log_std.exp()) ** 2 - log_std
            - 0.5 * math.log(2 * math.pi)).sum(-1)


def tanh_log_det(u):
    """sum log |d tanh(u) / du| = sum log(1 - tanh(u)^2), in a numerically stable form."""
    return (2.0 * (math.log(2.0) - u - F.softplus(-2.0 * u))).sum(-1)


class QNetwork(nn.Module):
    def __init__(self, obs_dim, act_dim, hidden=(256, 256), activation='relu'):
        super().__init__()
        self.net = mlp(obs_dim + act_dim, 1, hidden, activation)

    def forward(self, obs, act):
        return self.net(torch.cat([obs, act], dim=-1)).squeeze(-1)


class TwinQ(nn.Module):
    """Two Q networks evaluated as one batched network (stacked weights, torch.baddbmm):
    the same functions as two QNetworks at about half the per-call overhead."""

    def __init__(self, obs_dim, act_dim, hidden=(256, 256), activation='relu', n=2):
        super().__init__()
        sizes = [obs_dim + act_dim, *hidden, 1]
        self.weights = nn.ParameterList()
        self.biases = nn.ParameterList()
        for fan_in, fan_out in zip(sizes[:-1], sizes[1:]):
            bound = 1.0 / math.sqrt(fan_in)     # nn.Linear's default initialisation
            self.weights.append(nn.Parameter(torch.empty(n, fan_in, fan_out).uniform_(
                -bound, bound)))
            self.biases.append(nn.Parameter(torch.empty(n, 1, fan_out).uniform_(-bound, bound)))
        self.act = ACTIVATIONS[activation]()
        self.n = n

    def forward(self, obs, act):
        """(n, batch) Q values."""
        x = torch.cat([obs, act], dim=-1).unsqueeze(0).expand(self.n, -1, -1)
        last = len(self.weights) - 1
        for i, (w, b) in enumerate(zip(self.weights, self.biases)):
            x = torch.baddbmm(b, x, w)
            if i < last:
                x = self.act(x)
        return x.squeeze(-1)


class ValueNetwork(nn.Module):
    def __init__(self, obs_dim, hidden=(64, 64), activation='tanh'):
        super().__init__()
        self.net = mlp(obs_dim, 1, hidden, activation)

    def forward(self, obs):
        return self.net(obs).squeeze(-1)


ACTORS = {cls.kind: cls for cls in (SquashedGaussianActor, DeterministicActor, GaussianActor)}


def describe(actor: nn.Module, obs_dim: int, hidden, activation: str) -> str:
    """The JSON network description that build_actor() turns back into the same module."""
    return json.dumps({'kind': actor.kind, 'obs_dim': obs_dim, 'act_dim': actor.act_dim,
                       'hidden': list(hidden), 'activation': activation}, sort_keys=True)


def build_actor(description: str) -> nn.Module:
    """An actor from its JSON description; ValueError if it is not one we can build."""
    spec = parse_network(description)
    return ACTORS[spec.kind](spec.obs_dim, spec.act_dim, list(spec.hidden), spec.activation)
