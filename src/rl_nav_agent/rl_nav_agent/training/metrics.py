"""Training statistics: a CSV file (appended across restarts) and a learning-curve PNG."""

from __future__ import annotations

import csv
import pathlib

FIELDS = ['wall_time', 'env_steps', 'gradient_steps', 'policy_version', 'episodes',
          'success_rate', 'collision_rate', 'mean_return', 'updates_per_second',
          'transitions_lost', 'critic_loss', 'actor_loss', 'alpha', 'policy_loss',
          'value_loss', 'entropy', 'approx_kl', 'q', 'q_std']


class MetricsLog:
    def __init__(self, path):
        self.path = pathlib.Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        new = not self.path.exists() or self.path.stat().st_size == 0
        fields = FIELDS
        if not new:     # appending after a restart: keep the file's own columns
            with open(self.path, newline='') as f:
                fields = next(csv.reader(f), None) or FIELDS
        self._fields = fields
        self._file = open(self.path, 'a', newline='')
        self._writer = csv.DictWriter(self._file, fieldnames=fields, extrasaction='ignore')
        if new:
            self._writer.writeheader()
            self._file.flush()

    def write(self, row: dict):
        self._writer.writerow({k: row.get(k, '') for k in self._fields})
        self._file.flush()

    def close(self):
        self._file.close()


def read_metrics(path) -> list[dict]:
    with open(path, newline='') as f:
        return list(csv.DictReader(f))


def plot_learning_curve(csv_path, png_path, evaluations=()) -> pathlib.Path | None:
    """Success rate and mean return against environment steps; None if no data yet.
    evaluations: (env_steps, success, collision, label) of held-out evaluations, marked
    on the rates (filled: success, open: collision)."""
    rows = [r for r in read_metrics(csv_path) if r.get('episodes') not in ('', '0')]
    if not rows:
        return None
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    steps = [int(r['env_steps']) for r in rows]
    success = [float(r['success_rate'] or 0) for r in rows]
    collision = [float(r['collision_rate'] or 0) for r in rows]
    ret = [float(r['mean_return'] or 0) for r in rows]
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    ax1.plot(steps, success, label='training success')
    ax1.plot(steps, collision, label='training collision')
    for k, (at, ok, bad, label) in enumerate(evaluations):
        marker = 'osD^'[k % 4]
        ax1.scatter([at], [ok], marker=marker, s=60, color='tab:blue', edgecolor='black',
                    zorder=5, label=f'held-out, {label}: success {ok:.0%}')
        ax1.scatter([at], [bad], marker=marker, s=60, facecolor='white',
                    edgecolor='tab:orange', zorder=5,
                    label=f'held-out, {label}: collision {bad:.0%}')
    ax1.set_ylabel('rate (last episodes)')
    ax1.set_ylim(0, 1)
    ax1.legend(loc='upper left', fontsize='small')
    ax1.grid(alpha=0.3)
    ax2.plot(steps, ret, color='tab:green')
    ax2.set_ylabel('mean episode return')
    ax2.set_xlabel('environment steps')
    ax2.grid(alpha=0.3)
    fig.tight_layout()
    png_path = pathlib.Path(png_path)
    fig.savefig(png_path, dpi=100)
    plt.close(fig)
    return png_path
