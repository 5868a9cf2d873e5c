"""Policy files (core/policy_file.py): raw arrays and JSON, never pickles; written
atomically, never overwritten; every defect is a WeightsError naming the file."""

import numpy as np
import pytest
import torch

from rl_nav_agent.algorithms.networks import SquashedGaussianActor, describe
from rl_nav_agent.core.policy import Policy
from rl_nav_agent.core.policy_file import load_policy, save_policy
from rl_nav_agent.core.weights import WeightsError, export_actor


def bundle():
    torch.manual_seed(0)
    actor = SquashedGaussianActor(25, 2, (16, 16))
    return export_actor(actor, 7, 'sac', describe(actor, 25, (16, 16), 'relu'), 25, 2,
                        gradient_steps=123, env_steps=456)


def test_round_trip_keeps_every_tensor_and_acts_the_same(tmp_path):
    b = bundle()
    path = save_policy(b, tmp_path / 'p.npz', provenance={'command': 'make demo', 'seed': 3})
    again, provenance = load_policy(path)
    assert provenance == {'command': 'make demo', 'seed': 3}
    assert (again.version, again.algorithm, again.gradient_steps) == (7, 'sac', 123)
    assert set(again.tensors) == set(b.tensors)
    assert all(np.array_equal(again.tensors[k], b.tensors[k]) for k in b.tensors)
    obs = np.linspace(0, 1, 25, dtype=np.float32)
    p1, p2 = Policy(25, 2), Policy(25, 2)
    p1.load(b)
    p2.load(again)
    assert np.array_equal(p1.act(obs, True)[0], p2.act(obs, True)[0])
    assert not list(tmp_path.glob('*.tmp'))


def test_never_overwrites(tmp_path):
    path = save_policy(bundle(), tmp_path / 'p.npz')
    before = path.read_bytes()
    with pytest.raises(FileExistsError, match='not overwriting'):
        save_policy(bundle(), path)
    assert path.read_bytes() == before


def test_defects_are_weights_errors_naming_the_file(tmp_path):
    with pytest.raises(WeightsError, match='does not exist'):
        load_policy(tmp_path / 'missing.npz')
    (tmp_path / 'junk.npz').write_bytes(b'not a zip file')
    with pytest.raises(WeightsError, match='junk.npz'):
        load_policy(tmp_path / 'junk.npz')
    np.savez(tmp_path / 'other.npz', x=np.zeros(3))
    with pytest.raises(WeightsError, match='not an rl_nav policy'):
        load_policy(tmp_path / 'other.npz')
    # an object array needs pickle to load: refused, nothing is unpickled
    np.savez(tmp_path / 'pickled.npz', __meta__=np.array([{'a': 1}], dtype=object))
    with pytest.raises(WeightsError, match='pickled.npz'):
        load_policy(tmp_path / 'pickled.npz')


def test_a_file_with_a_bad_tensor_is_refused_by_the_actor_import(tmp_path):
    b = bundle()
    name = next(iter(b.tensors))
    b.tensors[name] = np.full_like(b.tensors[name], np.nan)
    again, _ = load_policy(save_policy(b, tmp_path / 'nan.npz'))
    with pytest.raises(WeightsError, match='non-finite'):
        Policy(25, 2).load(again)
