"""Resuming a trainer from its run folder's checkpoint (training/intake.py starts with it)."""

from __future__ import annotations

import os
import pathlib
import time

from rl_nav_agent.training.checkpoint import CheckpointError, load_checkpoint
from rl_nav_agent.training.learner import LearnerConfig, make_learner


class ResumeError(ValueError):
    """A readable checkpoint of another configuration: the trainer must not start."""


def remove_torn_writes(checkpoint_path: pathlib.Path, log):
    """A checkpoint is written to a temporary file renamed only once complete: one still
    there is the torn remains of a write cut short (a killed trainer)."""
    torn = sorted(checkpoint_path.parent.glob(checkpoint_path.name + '.*.tmp'))
    for path in torn:
        path.unlink(missing_ok=True)
    if torn:
        log.warning(f'removed {len(torn)} unfinished checkpoint write(s) ({torn[0].name}...) '
                    f'left by an interrupted trainer; {checkpoint_path.name} is intact')


def resumable(checkpoint_path: pathlib.Path, cfg: LearnerConfig, log):
    """The learner restored from the checkpoint, or None: one that cannot be read is set
    aside (renamed, never deleted) and training starts afresh; a readable one of another
    configuration raises ResumeError and is left alone."""
    try:
        state = load_checkpoint(checkpoint_path)
        dims = int(state['obs_dim']), int(state['act_dim'])
    except (CheckpointError, KeyError, TypeError, ValueError) as exc:
        kept = checkpoint_path.with_name(f'checkpoint.unreadable-{int(time.time())}.pt')
        os.replace(checkpoint_path, kept)
        log.error(f'cannot resume: {exc}; kept the file as {kept.name} and starting from '
                  'scratch')
        return None
    learner = make_learner(cfg, *dims)
    try:
        learner.restore(state)
    except ValueError as exc:
        raise ResumeError(
            f'{checkpoint_path} was written by another configuration ({exc}); this trainer '
            f'runs {cfg.algorithm} with hidden {list(cfg.hidden)}. Use another run_dir, the '
            "checkpoint's configuration, or resume:=false (the file is left as it is)") from None
    return learner
