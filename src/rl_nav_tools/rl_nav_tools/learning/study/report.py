"""The study's outputs: a markdown table over variants (final success and collision, mean
and spread over seeds, steps to 80 % success) and learning-curve plots with the spread
shaded."""

from __future__ import annotations

import pathlib

import numpy as np


def steps_to(curve: list[dict], level: float = 0.8):
    """Environment steps at the first evaluation with success >= level, or None."""
    return next((p['steps'] for p in curve if p['success'] >= level), None)


def summarize(results: dict) -> list[dict]:
    """results: variant name -> [curve per seed]; one row per variant."""
    rows = []
    for name, curves in results.items():
        success = np.array([c[-1]['success'] for c in curves])
        collision = np.array([c[-1]['collision'] for c in curves])
        reach = [steps_to(c) for c in curves]
        reached = [r for r in reach if r is not None]
        rows.append({'variant': name, 'seeds': len(curves),
                     'success_mean': float(success.mean()),
                     'success_std': float(success.std()),
                     'collision_mean': float(collision.mean()),
                     'collision_std': float(collision.std()),
                     'final_success': success.tolist(), 'final_collision': collision.tolist(),
                     'steps_to_80': reach,
                     'steps_to_80_mean': float(np.mean(reached)) if reached else None})
    return rows


def markdown(rows: list[dict], steps: int) -> str:
    lines = [f'| variant | seeds | final success | final collision | steps to 80 % '
             f'success (of {steps:,}) |', '|---|---:|---:|---:|---:|']
    for r in rows:
        reached = [s for s in r['steps_to_80'] if s is not None]
        to80 = (f"{r['steps_to_80_mean']:,.0f} ({len(reached)}/{r['seeds']} seeds)"
                if reached else f"not reached (0/{r['seeds']})")
        lines.append(f"| {r['variant']} | {r['seeds']} | {100 * r['success_mean']:.0f} % "
                     f"± {100 * r['success_std']:.0f} | {100 * r['collision_mean']:.0f} % "
                     f"± {100 * r['collision_std']:.0f} | {to80} |")
    return '\n'.join(lines) + '\n'


def plot_curves(results: dict, path: pathlib.Path, title: str):
    """Success over environment steps per variant: mean line, min-max over seeds shaded."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(9, 5))
    for name, curves in results.items():
        n = min(len(c) for c in curves)
        steps = [p['steps'] for p in curves[0][:n]]
        success = np.array([[p['success'] for p in c[:n]] for c in curves])
        line, = ax.plot(steps, success.mean(0), label=name)
        ax.fill_between(steps, success.min(0), success.max(0), alpha=0.2,
                        color=line.get_color())
    ax.set_xlabel('environment steps')
    ax.set_ylabel('held-out success')
    ax.set_ylim(-0.02, 1.02)
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize='x-small', ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
