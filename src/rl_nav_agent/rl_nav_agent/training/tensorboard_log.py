"""Training statistics as TensorBoard scalars, grouped the way CleanRL and stable-baselines3
users know them:

    losses/  what the learner optimises and its internals: critic_loss, actor_loss,
             alpha_loss, policy_loss, value_loss, alpha (SAC's temperature), entropy,
             q (mean Q of the batch) and q_std, approx_kl, explained_variance, learning_rate
    charts/  what training does: success_rate, collision_rate (last episodes), mean_return,
             episodes, updates_per_second, env_steps_per_second, gradient_steps,
             policy_version, transitions_lost
    eval/    held-out evaluations: eval/<simulator>/success_rate, collision_rate,
             timeout_rate, spl, mean_return (written by the demo after training)

The x axis is environment steps. Several writers may share one folder (the trainer during
training, the demo's evaluation afterwards): TensorBoard reads all of their event files.
"""

from __future__ import annotations

import math
import pathlib

CHARTS = ('success_rate', 'collision_rate', 'mean_return', 'episodes', 'updates_per_second',
          'env_steps_per_second', 'gradient_steps', 'policy_version', 'transitions_lost')
NOT_LOGGED = ('wall_time', 'env_steps')
EVAL = ('success_rate', 'collision_rate', 'timeout_rate', 'spl', 'mean_return',
        'mean_path_length_m')


def tag_of(key: str) -> str | None:
    """The TensorBoard tag of a statistics row's key (None: not a scalar we log)."""
    if key in NOT_LOGGED:
        return None
    return f'charts/{key}' if key in CHARTS else f'losses/{key}'


class TensorBoardLog:
    """A SummaryWriter on <folder>; ImportError where tensorboard is not installed."""

    def __init__(self, folder, suffix: str = ''):
        from torch.utils.tensorboard import SummaryWriter   # needs the tensorboard package
        self.folder = pathlib.Path(folder)
        self.writer = SummaryWriter(str(self.folder), filename_suffix=suffix)

    def write(self, row: dict, step: int):
        """One statistics row (MetricsLog's fields and the learner's stats) at env step."""
        for key, value in row.items():
            tag = tag_of(key)
            if tag is None or value in ('', None):
                continue
            value = float(value)
            if math.isfinite(value):
                self.writer.add_scalar(tag, value, step)
        self.writer.flush()

    def write_eval(self, result: dict, simulator: str, step: int):
        """An evaluation's rates (evaluate.py's result) under eval/<simulator>/."""
        for key in EVAL:
            if key in result and math.isfinite(float(result[key])):
                self.writer.add_scalar(f'eval/{simulator}/{key}', float(result[key]), step)
        self.writer.flush()

    def close(self):
        self.writer.close()


def read_scalars(folder) -> dict[str, list[tuple[int, float]]]:
    """Every scalar in the event files under folder, read with TensorBoard's own reader:
    {tag: [(step, value), ...]} (for tests and reports)."""
    from tensorboard.backend.event_processing.event_multiplexer import EventMultiplexer
    mux = EventMultiplexer()
    mux.AddRunsFromDirectory(str(folder))
    mux.Reload()
    scalars: dict[str, list[tuple[int, float]]] = {}
    for run, tags in mux.Runs().items():
        for tag in tags.get('scalars', []):
            scalars.setdefault(tag, []).extend(
                (e.step, e.value) for e in mux.Scalars(run, tag))
    for values in scalars.values():
        values.sort()
    return scalars


def main(argv=None):
    """python -m rl_nav_agent.training.tensorboard_log runs/<name>/tensorboard: every tag,
    its number of points and its last (step, value), read with TensorBoard's reader."""
    import sys
    args = sys.argv[1:] if argv is None else argv
    if len(args) != 1:
        print('usage: python -m rl_nav_agent.training.tensorboard_log <folder>',
              file=sys.stderr)
        return 2
    scalars = read_scalars(args[0])
    if not scalars:
        print(f'{args[0]}: no TensorBoard scalars', file=sys.stderr)
        return 1
    for tag, values in sorted(scalars.items()):
        step, value = values[-1]
        print(f'{tag:40s} {len(values):5d} points, last {value:.6g} at step {step}')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
