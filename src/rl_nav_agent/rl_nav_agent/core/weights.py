"""Policy weights as raw float32 arrays (the content of rl_nav_msgs/PolicyWeights), and
their validation before an agent swaps them in. Never pickles; torch is imported only to
turn weights into a torch module (import_actor)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from rl_nav_agent.core.network_spec import NetworkSpec, parse_network


class WeightsError(ValueError):
    """Weights that cannot be used: wrong shapes, wrong names, non-finite values, ..."""


@dataclass
class PolicyBundle:
    version: int
    algorithm: str
    network: str                      # JSON, see networks.describe()
    obs_dim: int
    act_dim: int
    tensors: dict = field(default_factory=dict)     # name -> float32 ndarray
    obs_mean: np.ndarray | None = None
    obs_var: np.ndarray | None = None
    obs_clip: float = 10.0
    gradient_steps: int = 0
    env_steps: int = 0
    observation_layout: str = ''      # ObservationConfig.layout it was trained on ('' unknown)


def export_actor(actor, version: int, algorithm: str, network: str,
                 obs_dim: int, act_dim: int, **extra) -> PolicyBundle:
    tensors = {name: t.detach().cpu().numpy().astype(np.float32, copy=True)
               for name, t in actor.state_dict().items()}
    return PolicyBundle(version, algorithm, network, obs_dim, act_dim, tensors, **extra)


ALGORITHMS = ('sac', 'td3', 'ddpg', 'ppo', 'a2c', 'reinforce', 'trpo',
              'qprop')                  # what trainers publish


def check_bundle(bundle: PolicyBundle, expected_obs_dim: int | None = None,
                 expected_act_dim: int | None = None) -> NetworkSpec:
    """The network spec of a bundle whose tensors fit it (names, shapes, finite values) and
    whose normalisation statistics are valid; WeightsError naming what is not (the caller
    keeps its current policy). Needs no torch."""
    if bundle.algorithm not in ALGORITHMS:
        raise WeightsError(f'unknown algorithm {bundle.algorithm!r} (known: '
                           f"{', '.join(ALGORITHMS)})")
    if expected_obs_dim is not None and bundle.obs_dim != expected_obs_dim:
        raise WeightsError(f'policy expects {bundle.obs_dim} observation values, this agent '
                           f'builds {expected_obs_dim}')
    if expected_act_dim is not None and bundle.act_dim != expected_act_dim:
        raise WeightsError(f'policy produces {bundle.act_dim} actions, expected '
                           f'{expected_act_dim}')
    try:
        spec = parse_network(bundle.network)
    except ValueError as exc:
        raise WeightsError(str(exc)) from exc
    shapes = spec.tensor_shapes()
    names, given = set(shapes), set(bundle.tensors)
    if names != given:
        raise WeightsError(f'tensor names differ from the network: missing '
                           f'{sorted(names - given)[:5]}, unexpected {sorted(given - names)[:5]}')
    for name, shape in shapes.items():
        data = np.asarray(bundle.tensors[name], dtype=np.float32)
        if tuple(data.shape) != shape:
            raise WeightsError(f"tensor '{name}' has shape {tuple(data.shape)}, the network "
                               f'needs {shape}')
        if not np.all(np.isfinite(data)):
            raise WeightsError(f"tensor '{name}' has non-finite values")
    for stats, label in ((bundle.obs_mean, 'observation_mean'),
                         (bundle.obs_var, 'observation_var')):
        if stats is not None and len(stats) not in (0, bundle.obs_dim):
            raise WeightsError(f'{label} has {len(stats)} values, expected {bundle.obs_dim}')
    if bundle.obs_var is not None and len(bundle.obs_var) and (
            np.any(np.asarray(bundle.obs_var) < 0) or not math.isfinite(bundle.obs_clip)):
        raise WeightsError('observation normalisation statistics are invalid')
    return spec


def import_actor(bundle: PolicyBundle, expected_obs_dim: int | None = None,
                 expected_act_dim: int | None = None):
    """The torch actor a bundle describes, its tensors loaded (check_bundle first)."""
    import torch
    from rl_nav_agent.algorithms.networks import build_actor
    check_bundle(bundle, expected_obs_dim, expected_act_dim)
    actor = build_actor(bundle.network)
    actor.load_state_dict({name: torch.from_numpy(np.array(data, dtype=np.float32))
                           for name, data in bundle.tensors.items()})
    actor.eval()
    return actor


def tensor_from_flat(name: str, shape, data) -> np.ndarray:
    """A tensor from a message's shape and row-major data; WeightsError if they disagree."""
    shape = tuple(int(s) for s in shape)
    data = np.asarray(data, dtype=np.float32)
    if int(np.prod(shape, dtype=np.int64)) != data.size:
        raise WeightsError(f"tensor '{name}': {data.size} values for shape {shape}")
    return data.reshape(shape)
