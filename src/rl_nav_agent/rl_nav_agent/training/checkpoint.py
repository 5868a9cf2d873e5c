"""Checkpoints: written atomically (temporary file, fsync, rename), read back with
torch.load(weights_only=True) so a checkpoint can never run code."""

from __future__ import annotations

import os
import pathlib
import tempfile

import torch


class CheckpointError(RuntimeError):
    """A checkpoint that cannot be read (corrupt, truncated, or not ours)."""


def save_checkpoint(path, state: dict) -> pathlib.Path:
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=path.name + '.', suffix='.tmp', dir=path.parent)
    try:
        with os.fdopen(fd, 'wb') as f:
            torch.save(state, f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
        dir_fd = os.open(path.parent, os.O_RDONLY)
        try:
            os.fsync(dir_fd)
        finally:
            os.close(dir_fd)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return path


def load_checkpoint(path) -> dict:
    path = pathlib.Path(path)
    try:
        state = torch.load(path, map_location='cpu', weights_only=True)
    except FileNotFoundError:
        raise
    except Exception as exc:   # corrupt zip, truncated file, disallowed (pickled) objects
        raise CheckpointError(f'{path}: not a readable rl_nav checkpoint ({exc})') from exc
    if not isinstance(state, dict) or 'format' not in state:
        raise CheckpointError(f'{path}: not an rl_nav checkpoint (no format field)')
    return state
