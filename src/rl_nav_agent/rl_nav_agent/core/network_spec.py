"""An actor's JSON description (the `network` field of rl_nav_msgs/PolicyWeights), read
without torch: what kind of actor it is, its sizes, and the tensors its weights must have.
algorithms/networks.py builds the torch module from it; core/numpy_actor.py runs it."""

from __future__ import annotations

import json
from dataclasses import dataclass

KINDS = ('squashed_gaussian', 'deterministic', 'gaussian')
ACTIVATION_NAMES = ('relu', 'tanh')
# the squashed Gaussian actor's log-std is soft-clamped into this range (both backends)
LOG_STD_MIN, LOG_STD_MAX = -5.0, 2.0


@dataclass(frozen=True)
class NetworkSpec:
    kind: str
    obs_dim: int
    act_dim: int
    hidden: tuple
    activation: str

    @property
    def outputs(self) -> int:
        """Width of the last layer: mean and log-std for SAC's actor, the mean otherwise."""
        return 2 * self.act_dim if self.kind == 'squashed_gaussian' else self.act_dim

    def tensor_shapes(self) -> dict:
        """{name: shape} of the actor's state_dict: nn.Sequential's Linear layers sit at
        the even indices (an activation between two), the Gaussian actor adds its log-std."""
        sizes = [self.obs_dim, *self.hidden, self.outputs]
        shapes = {}
        for i, (fan_in, fan_out) in enumerate(zip(sizes[:-1], sizes[1:])):
            shapes[f'net.{2 * i}.weight'] = (fan_out, fan_in)
            shapes[f'net.{2 * i}.bias'] = (fan_out,)
        if self.kind == 'gaussian':
            shapes['log_std'] = (self.act_dim,)
        return shapes


def parse_network(description: str) -> NetworkSpec:
    """The spec of a JSON network description; ValueError if it is not one we can build."""
    try:
        spec = json.loads(description)
        kind, obs_dim, act_dim = spec['kind'], int(spec['obs_dim']), int(spec['act_dim'])
        hidden = tuple(int(h) for h in spec['hidden'])
        activation = spec.get('activation', 'relu')
    except (ValueError, KeyError, TypeError) as exc:
        raise ValueError(f'network description is not valid: {exc} ({description[:200]!r})')
    if kind not in KINDS:
        raise ValueError(f"unknown actor kind {kind!r} (known: {sorted(KINDS)})")
    if activation not in ACTIVATION_NAMES:
        raise ValueError(f'unknown activation {activation!r}')
    if obs_dim < 1 or act_dim < 1 or any(h < 1 for h in hidden):
        raise ValueError(f'bad dimensions in network description {spec}')
    return NetworkSpec(kind, obs_dim, act_dim, hidden, activation)
