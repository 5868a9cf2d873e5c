"""export_policy --format onnx: the actor in ONNX Runtime gives the NumPy actor's actions on
1,000 recorded observations (max difference 1e-5), for each kind of actor (SAC's squashed
Gaussian, TD3's deterministic actor, the on-policy Gaussian with observation statistics),
with the observation layout in the model's metadata; the shipped .onnx is the shipped
.npz's export, and the model card's Python lines run."""

import dataclasses
import pathlib
import re
import subprocess
import sys

import numpy as np
import onnxruntime as ort
import pytest

from rl_nav_agent.core.observation import ObservationConfig
from rl_nav_agent.core.policy import Policy
from rl_nav_agent.core.policy_file import load_policy
from rl_nav_agent.training.learner import LearnerConfig, make_learner
from rl_nav_tools.learning.demonstrations import expert_transitions
from rl_nav_tools.run.export_policy import main as export_main, write_onnx
from rl_nav_tools.run.onnx_export import actor_model

ROOT = pathlib.Path(__file__).resolve().parents[1]
SHIPPED = ROOT / 'policies' / 'sac_random_obstacles.npz'


@pytest.fixture(scope='module')
def observations() -> np.ndarray:
    """1,000 observations recorded from the expert's episodes (the default layout)."""
    obs = []
    for r in expert_transitions(20, seed=77, noise=0.3):
        obs.append(r.observation)
        if len(obs) == 1000:
            break
    assert len(obs) == 1000
    return np.asarray(obs, np.float32)


def onnx_actions(bundle, tmp_path, observations):
    path = write_onnx(bundle, tmp_path / f'{bundle.algorithm}.onnx')
    session = ort.InferenceSession(str(path), providers=['CPUExecutionProvider'])
    meta = session.get_modelmeta().custom_metadata_map
    return session.run(['action'], {'observation': observations})[0], meta


def numpy_actions(bundle, observations):
    policy = Policy(bundle.obs_dim, bundle.act_dim, backend='numpy')
    policy.load(bundle)
    return policy.act_batch(observations, deterministic=True)[0]


def test_the_shipped_policy_in_onnx_runtime_acts_as_the_numpy_actor(tmp_path, observations):
    bundle, _ = load_policy(SHIPPED)
    got, meta = onnx_actions(bundle, tmp_path, observations)
    want = numpy_actions(bundle, observations)
    assert got.shape == want.shape == (1000, 2)
    assert np.abs(got - want).max() <= 1e-5
    assert meta['observation_layout'] == ObservationConfig().layout == bundle.observation_layout
    assert meta['algorithm'] == 'sac' and meta['observation_dim'] == '45'
    # the shipped .onnx is this export of the shipped .npz
    shipped = SHIPPED.with_suffix('.onnx').read_bytes()
    assert shipped == actor_model(bundle).SerializeToString(), \
        'policies/sac_random_obstacles.onnx is stale: export it again (policies/README.md)'


@pytest.mark.parametrize('algorithm', ['td3', 'ppo'])
def test_every_kind_of_actor_exports_exactly(tmp_path, observations, algorithm):
    obs_dim = observations.shape[1]
    learner = make_learner(LearnerConfig(algorithm=algorithm, hidden=(32, 16)), obs_dim, 2)
    bundle = learner.new_policy_version()
    if algorithm == 'ppo':          # with observation statistics: normalised, clipped
        rng = np.random.default_rng(0)
        bundle = dataclasses.replace(
            bundle, obs_mean=rng.uniform(0, 1, obs_dim).astype(np.float32),
            obs_var=rng.uniform(0.01, 0.2, obs_dim).astype(np.float32), obs_clip=3.0)
    got, meta = onnx_actions(bundle, tmp_path, observations)
    want = numpy_actions(bundle, observations)
    assert np.abs(got - want).max() <= 1e-5
    assert meta['algorithm'] == algorithm
    assert np.ptp(want, axis=0).min() > 1e-3      # the check is not on constant actions


def test_export_policy_refuses_to_overwrite_and_names_its_arguments(tmp_path, capsys):
    out = tmp_path / 'p.onnx'
    assert export_main(['--policy', str(SHIPPED), '--out', str(out), '--format', 'onnx']) == 0
    before = out.read_bytes()
    assert export_main(['--policy', str(SHIPPED), '--out', str(out), '--format', 'onnx']) == 2
    assert 'exists; not overwriting' in capsys.readouterr().err and out.read_bytes() == before
    with pytest.raises(SystemExit):
        export_main(['--policy', str(SHIPPED), '--out', str(tmp_path / 'q.npz')])
    assert '--format onnx' in capsys.readouterr().err
    assert export_main(['--run', str(tmp_path / 'nothing'), '--out', str(tmp_path / 'r.onnx'),
                        '--format', 'onnx']) == 2


def test_the_model_cards_python_lines_run():
    card = (ROOT / 'policies' / 'README.md').read_text()
    code = re.search(r'```python\n(.*?)```', card, re.S).group(1)
    done = subprocess.run([sys.executable, '-c', code + '\nprint(v, w)'], cwd=ROOT,
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    v, w = map(float, done.stdout.split())
    assert 0.0 <= v <= 0.5 and -2.0 <= w <= 2.0
