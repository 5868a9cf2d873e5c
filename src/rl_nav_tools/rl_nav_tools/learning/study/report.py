"""The study's outputs: a markdown table over variants (final success and collision, mean
and spread over seeds, a 95 % interval on the success over every final episode, steps to
80 % success), learning-curve plots with the spread shaded, and the sensitivity of each
algorithm to its hyper-parameters (final success over the trials of its search: a table and
a box plot)."""

from __future__ import annotations

import pathlib

import numpy as np


def steps_to(curve: list[dict], level: float = 0.8):
    """Environment steps at the first evaluation with success >= level, or None."""
    return next((p['steps'] for p in curve if p['success'] >= level), None)


def wilson(successes: float, n: int, z: float = 1.96) -> tuple[float, float]:
    """The Wilson score interval of a success rate (95 % at z = 1.96): unlike the normal
    approximation it stays within [0, 1] and is not empty at 0 or n successes."""
    if n <= 0:
        raise ValueError('an interval needs at least one episode')
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * np.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return float(max(0.0, centre - half)), float(min(1.0, centre + half))


def summarize(results: dict, episodes: int) -> list[dict]:
    """results: variant name -> [curve per seed], each final point evaluated on `episodes`
    held-out episodes; one row per variant."""
    rows = []
    for name, curves in results.items():
        success = np.array([c[-1]['success'] for c in curves])
        collision = np.array([c[-1]['collision'] for c in curves])
        reach = [steps_to(c) for c in curves]
        reached = [r for r in reach if r is not None]
        rows.append({'variant': name, 'seeds': len(curves),
                     'success_mean': float(success.mean()),
                     'success_std': float(success.std()),
                     'success_ci95': wilson(round(float(success.sum()) * episodes),
                                            episodes * len(curves)),
                     'collision_mean': float(collision.mean()),
                     'collision_std': float(collision.std()),
                     'final_success': success.tolist(), 'final_collision': collision.tolist(),
                     'steps_to_80': reach,
                     'steps_to_80_mean': float(np.mean(reached)) if reached else None})
    return rows


def markdown(rows: list[dict], steps: int) -> str:
    lines = [f'| variant | seeds | final success | 95 % interval | final collision | '
             f'steps to 80 % success (of {steps:,}) |', '|---|---:|---:|---:|---:|---:|']
    for r in rows:
        reached = [s for s in r['steps_to_80'] if s is not None]
        to80 = (f"{r['steps_to_80_mean']:,.0f} ({len(reached)}/{r['seeds']} seeds)"
                if reached else f"not reached (0/{r['seeds']})")
        low, high = r['success_ci95']
        lines.append(f"| {r['variant']} | {r['seeds']} | {100 * r['success_mean']:.0f} % "
                     f"± {100 * r['success_std']:.0f} | {100 * low:.0f}-{100 * high:.0f} % | "
                     f"{100 * r['collision_mean']:.0f} % "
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


def sensitivity(searches: list[dict]) -> list[dict]:
    """Per algorithm, the final held-out success of every completed trial of its search;
    pruned trials stopped before their end and have none: each is listed in `pruned` by
    where it last reported (steps, score = success - 0.5 x collision), not in the spread."""
    rows = []
    for s in searches:
        finals = [t['success'] for t in s['trial_results'] if t['state'] == 'COMPLETE']
        pruned = [(t.get('last_steps'), t.get('last_score')) for t in s['trial_results']
                  if t['state'] == 'PRUNED']
        rows.append({'algorithm': s['algorithm'], 'trials': len(s['trial_results']),
                     'completed': len(finals), 'finals': finals, 'pruned': pruned,
                     'min': min(finals) if finals else None,
                     'median': float(np.median(finals)) if finals else None,
                     'max': max(finals) if finals else None})
    return rows


def _pruned_cell(pruned) -> str:
    """'score 0.47 at 10,000 steps; ...' for the pruned trials, '-' for none."""
    return '; '.join('stopped before reporting' if steps is None else
                     f'score {score:.2f} at {steps:,} steps' for steps, score in pruned) or '-'


def sensitivity_markdown(rows: list[dict]) -> str:
    lines = ['| algorithm | trials (completed) | final success: min | median | max | spread | '
             'pruned trials: where they stood |',
             '|---|---:|---:|---:|---:|---:|---|']
    for r in rows:
        pruned = _pruned_cell(r.get('pruned', ()))
        if not r['finals']:
            lines.append(f"| {r['algorithm']} | {r['trials']} (0) | - | - | - | - | {pruned} |")
            continue
        lines.append(f"| {r['algorithm']} | {r['trials']} ({r['completed']}) | "
                     f"{100 * r['min']:.0f} % | {100 * r['median']:.0f} % | "
                     f"{100 * r['max']:.0f} % | {100 * (r['max'] - r['min']):.0f} points | "
                     f'{pruned} |')
    return '\n'.join(lines) + '\n'


def plot_sensitivity(rows: list[dict], path: pathlib.Path, title: str):
    """A box per algorithm over the final success of its completed trials, each trial a dot."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    shown = [r for r in rows if r['finals']]
    fig, ax = plt.subplots(figsize=(1.6 * max(len(shown), 2) + 2, 4.5))
    if shown:
        ax.boxplot([r['finals'] for r in shown], widths=0.5)
        for i, r in enumerate(shown, start=1):
            ax.plot(np.full(len(r['finals']), i) + np.linspace(-0.08, 0.08, len(r['finals'])),
                    r['finals'], 'o', alpha=0.6)
        ax.set_xticks(range(1, len(shown) + 1), [r['algorithm'] for r in shown])
    ax.set_ylabel('final held-out success of a trial')
    ax.set_ylim(-0.02, 1.02)
    ax.set_title(title)
    ax.grid(alpha=0.3, axis='y')
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
