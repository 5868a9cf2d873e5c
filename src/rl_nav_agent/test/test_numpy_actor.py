"""The NumPy actor agent_node acts with (core/numpy_actor.py) against the torch modules it
stands for: the same tensors, the same deterministic actions, and the same sample and
log-probability for the same noise, for every actor kind; the torch-free validation
(network_spec, weights.check_bundle) expects exactly the torch modules' tensors."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest
import torch

from rl_nav_agent.algorithms.networks import (ACTIVATIONS, ACTORS, build_actor,
                                              gaussian_log_prob, seeded, tanh_log_det)
from rl_nav_agent.core.network_spec import ACTIVATION_NAMES, KINDS, parse_network
from rl_nav_agent.core.numpy_actor import NumpyActor
from rl_nav_agent.core.policy import Policy
from rl_nav_agent.core.weights import WeightsError, export_actor

OBS, ACT = 25, 2
CASES = [(kind, act) for kind in KINDS for act in ACTIVATION_NAMES]


def description(kind, activation, hidden=(32, 16)):
    return json.dumps({'kind': kind, 'obs_dim': OBS, 'act_dim': ACT, 'hidden': list(hidden),
                       'activation': activation})


def torch_actor(kind, activation, seed=0):
    actor = build_actor(description(kind, activation))
    seeded(torch.Generator().manual_seed(seed), actor)
    if kind == 'gaussian':
        with torch.no_grad():
            actor.log_std.copy_(torch.tensor([-0.3, 0.4]))
    return actor.eval()


def bundle_of(actor, kind, activation):
    return export_actor(actor, 1, {'squashed_gaussian': 'sac', 'deterministic': 'td3',
                                   'gaussian': 'ppo'}[kind], description(kind, activation),
                        OBS, ACT)


def test_the_spec_knows_every_torch_actor_and_its_tensors():
    assert set(KINDS) == set(ACTORS) and set(ACTIVATION_NAMES) == set(ACTIVATIONS)
    for kind, activation in CASES:
        for hidden in ((), (8,), (32, 16, 8)):
            desc = description(kind, activation, hidden)
            state = build_actor(desc).state_dict()
            assert parse_network(desc).tensor_shapes() == {
                name: tuple(t.shape) for name, t in state.items()}, (kind, hidden)


@pytest.mark.parametrize('kind,activation', CASES)
def test_numpy_actor_computes_what_the_torch_actor_does(kind, activation):
    actor = torch_actor(kind, activation)
    numpy_actor = NumpyActor.from_bundle(bundle_of(actor, kind, activation), OBS, ACT)
    rng = np.random.default_rng(1)
    x = rng.normal(0.0, 2.0, (64, OBS)).astype(np.float32)
    with torch.no_grad():
        t = torch.from_numpy(x)
        expected = actor.deterministic(t).numpy()
        np.testing.assert_allclose(numpy_actor.deterministic(x), expected, atol=1e-5)
        if kind == 'deterministic':
            with pytest.raises(ValueError, match='deterministic actor'):
                numpy_actor.sample_with(x, np.zeros((64, ACT), np.float32))
            return
        noise = rng.standard_normal((64, ACT)).astype(np.float32)
        mean, log_std = actor(t)
        u = mean + log_std.exp() * torch.from_numpy(noise)
        logp = gaussian_log_prob(u, mean, log_std)
        if kind == 'squashed_gaussian':          # as SquashedGaussianActor.sample
            want_a, want_logp = torch.tanh(u), logp - tanh_log_det(u)
        else:                                    # as GaussianActor.sample
            want_a, want_logp = u, actor.distribution(t).log_prob(u).sum(-1)
        got_a, got_logp = numpy_actor.sample_with(x, noise)
        np.testing.assert_allclose(got_a, want_a.numpy(), atol=1e-5)
        np.testing.assert_allclose(got_logp, want_logp.numpy(), rtol=1e-4, atol=1e-4)


def test_both_policy_backends_act_alike():
    actor = torch_actor('squashed_gaussian', 'relu')
    bundle = bundle_of(actor, 'squashed_gaussian', 'relu')
    bundle.obs_mean = np.full(OBS, 0.5, np.float32)
    bundle.obs_var = np.full(OBS, 4.0, np.float32)
    policies = {b: Policy(OBS, ACT, seed=3, backend=b) for b in ('torch', 'numpy')}
    for policy in policies.values():
        policy.load(bundle)
    obs = np.random.default_rng(2).normal(size=(16, OBS)).astype(np.float32)
    det = {b: p.act_batch(obs, deterministic=True)[0] for b, p in policies.items()}
    np.testing.assert_allclose(det['numpy'], det['torch'], atol=1e-5)
    one = policies['numpy'].act(obs[0], deterministic=True)
    np.testing.assert_allclose(one[0], det['torch'][0], atol=1e-5)
    assert math.isnan(one[1])
    # sampled: in (-1, 1), a finite log-prob, and spread around the deterministic action
    a, logp, raw = policies['numpy'].act_batch(np.repeat(obs[:1], 2000, 0))
    assert a.dtype == np.float32 and np.all(np.abs(a) < 1) and np.all(np.isfinite(logp))
    assert np.allclose(a, raw) and a.std(0).min() > 0.01
    torch_a = policies['torch'].act_batch(np.repeat(obs[:1], 2000, 0))[0]
    np.testing.assert_allclose(a.mean(0), torch_a.mean(0), atol=0.05)   # one distribution
    with pytest.raises(ValueError, match='backend'):
        Policy(OBS, ACT, backend='jax')


def test_numpy_backend_refuses_bad_weights_as_the_torch_one_does():
    actor = torch_actor('deterministic', 'tanh')
    bundle = bundle_of(actor, 'deterministic', 'tanh')
    bad = bundle_of(actor, 'deterministic', 'tanh')
    bad.tensors['net.0.weight'] = bad.tensors['net.0.weight'][:, :-1]
    nan = bundle_of(actor, 'deterministic', 'tanh')
    nan.tensors['net.2.bias'] = nan.tensors['net.2.bias'] * np.nan
    for backend in ('torch', 'numpy'):
        policy = Policy(OBS, ACT, backend=backend)
        policy.load(bundle)
        for wrong, match in ((bad, 'shape'), (nan, 'non-finite')):
            with pytest.raises(WeightsError, match=match):
                policy.load(wrong)
        assert policy.version == 1 and policy.actor is not None   # the old one stays


def test_agent_node_does_not_import_torch():
    """The agent's process needs NumPy for its policy, not torch (about 2 s of imports)."""
    code = "import sys, rl_nav_agent.nodes.agent_node; print('torch' in sys.modules)"
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                         check=True).stdout.strip()
    assert out == 'False'
