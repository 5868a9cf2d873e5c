"""A trained policy as a file: the actor's tensors as raw float32 arrays in a NumPy .npz
(read with allow_pickle=False: no code can hide in it), plus one JSON string with what the
agent needs to rebuild the actor (the PolicyWeights fields: algorithm, network, sizes,
observation normalisation) and free-form provenance (the command, seed and figures).

    save_policy(bundle, 'policies/sac_random_obstacles.npz', provenance={...})
    bundle, provenance = load_policy('policies/sac_random_obstacles.npz')

load_policy raises WeightsError naming the file and what is wrong; import_actor (weights.py)
then checks shapes and finiteness as it does for weights from the topic.
"""

from __future__ import annotations

import json
import os
import pathlib
import tempfile
import zipfile

import numpy as np

from rl_nav_agent.core.weights import PolicyBundle, WeightsError

FORMAT = 'rl_nav_policy/1'
META = '__meta__'


def write_new_file(path, write) -> pathlib.Path:
    """Create path atomically (write(f) fills a temporary file, renamed into place, with
    the umask's mode); FileExistsError rather than overwrite an existing policy file."""
    path = pathlib.Path(path)
    if path.exists():
        raise FileExistsError(f'{path} exists; not overwriting a policy file')
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name, suffix='.tmp')
    try:
        with os.fdopen(fd, 'wb') as f:
            write(f)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)        # a shared file, not mkstemp's private mode
        os.replace(tmp, path)
    except BaseException:
        pathlib.Path(tmp).unlink(missing_ok=True)
        raise
    return path


def save_policy(bundle: PolicyBundle, path, provenance: dict | None = None) -> pathlib.Path:
    """Write bundle to path atomically (a temporary file renamed); FileExistsError rather
    than overwrite an existing file."""
    meta = {'format': FORMAT, 'algorithm': bundle.algorithm, 'network': bundle.network,
            'obs_dim': bundle.obs_dim, 'act_dim': bundle.act_dim, 'version': bundle.version,
            'gradient_steps': bundle.gradient_steps, 'env_steps': bundle.env_steps,
            'obs_clip': bundle.obs_clip, 'observation_layout': bundle.observation_layout,
            'provenance': provenance or {}}
    arrays = {f'tensor/{name}': np.asarray(data, np.float32)
              for name, data in bundle.tensors.items()}
    if bundle.obs_mean is not None:
        arrays['obs_mean'] = np.asarray(bundle.obs_mean, np.float32)
        arrays['obs_var'] = np.asarray(bundle.obs_var, np.float32)
    arrays[META] = np.array(json.dumps(meta, sort_keys=True))
    return write_new_file(path, lambda f: np.savez_compressed(f, **arrays))


def load_policy(path) -> tuple[PolicyBundle, dict]:
    """(bundle, provenance) from a policy file; WeightsError if it is not one we can use."""
    path = pathlib.Path(path)
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {k: data[k] for k in data.files}
    except FileNotFoundError:
        raise WeightsError(f'policy file {path} does not exist') from None
    except (OSError, ValueError, zipfile.BadZipFile) as exc:
        raise WeightsError(f'policy file {path} is not a readable .npz: {exc}') from None
    try:
        meta = json.loads(str(arrays.pop(META)))
        if meta.get('format') != FORMAT:
            raise ValueError(f"format {meta.get('format')!r}, expected {FORMAT!r}")
        tensors = {k[len('tensor/'):]: v for k, v in arrays.items() if k.startswith('tensor/')}
        bundle = PolicyBundle(int(meta['version']), str(meta['algorithm']),
                              str(meta['network']), int(meta['obs_dim']),
                              int(meta['act_dim']), tensors, arrays.get('obs_mean'),
                              arrays.get('obs_var'), float(meta['obs_clip']),
                              int(meta['gradient_steps']), int(meta['env_steps']),
                              str(meta.get('observation_layout', '')))
    except (KeyError, TypeError, ValueError) as exc:
        raise WeightsError(f'policy file {path} is not an rl_nav policy: {exc}') from None
    return bundle, meta.get('provenance', {})
