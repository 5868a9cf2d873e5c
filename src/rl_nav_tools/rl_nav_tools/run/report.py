"""report: one self-contained HTML page per run (runs/<name>/report.html), to open or share.

    report runs/demo            # rewrite runs/demo/report.html from the run folder

It holds the configuration, the learning curve (with the evaluations marked), the
evaluation table of both simulators, the unseen-world table, the robustness table and plot
(when `robustness` has run on it), pictures of successful and failed episodes and the
time-to-skill figures, all read from the run folder (summary.json, learning_curve.png,
robustness.png, trajectories/, and runs/time_to_skill.json when the benchmark measured this
run). Pictures are embedded as data: URIs and the page has no
script and no link to anything outside itself, so it renders offline. `make demo` writes it.

Every figure on the page carries data-key="<dotted path in summary.json>" and
data-value="<the exact number>", so a test (or a reader's script) can check the page
against the summary it came from.
"""

from __future__ import annotations

import argparse
import base64
import datetime
import html
import json
import os
import pathlib
import sys
import tempfile

RATES = (('success_rate', 'success'), ('collision_rate', 'collision'),
         ('timeout_rate', 'timeout'))
STYLE = """
body { font: 15px/1.45 system-ui, -apple-system, 'Segoe UI', sans-serif; margin: 2em auto;
       max-width: 1100px; color: #222; padding: 0 1em; }
h1 { font-size: 1.6em; margin-bottom: 0.2em; } h2 { margin-top: 1.6em; font-size: 1.25em; }
.sub { color: #666; margin-top: 0; }
table { border-collapse: collapse; margin: 0.5em 0; }
th, td { border: 1px solid #ccc; padding: 0.3em 0.7em; text-align: right; }
th:first-child, td:first-child { text-align: left; }
th { background: #f1f1ee; }
.verdict { display: inline-block; padding: 0.2em 0.6em; border-radius: 4px; color: white; }
.yes { background: #2a8a3e; } .no { background: #b5532b; }
figure { display: inline-block; margin: 0.4em; text-align: center; vertical-align: top; }
figure img { max-width: 250px; border: 1px solid #ddd; }
figcaption { font-size: 0.85em; color: #444; }
img.curve { max-width: 100%; }
code { background: #f4f4f4; padding: 0 0.25em; }
"""


def _get(summary: dict, key: str):
    value = summary
    for part in key.split('.'):
        if not isinstance(value, dict) or part not in value:
            return None
        value = value[part]
    return value


def cell(summary: dict, key: str, kind: str = 'pct') -> str:
    """A <td> showing summary[key] (dotted), tagged with its key and exact value."""
    value = _get(summary, key)
    if value is None:
        return '<td>-</td>'
    if kind == 'pct':
        text = f'{float(value) + 0.0:.1%}'          # + 0.0: no '-0.0 %'
    elif kind == 's':
        text = f'{float(value):.0f} s'
    elif kind == 'int':
        text = f'{int(value):,}'
    elif kind == 'num1':
        text = f'{float(value):.1f}'
    else:
        text = f'{float(value):.3f}'
    return (f'<td data-key="{html.escape(key)}" data-value="{html.escape(repr(value))}">'
            f'{text}</td>')


def _image(path: pathlib.Path, alt: str, css: str = '') -> str:
    if not path.exists():
        return f'<p>({html.escape(path.name)} missing)</p>'
    data = base64.b64encode(path.read_bytes()).decode()
    return (f'<img class="{css}" alt="{html.escape(alt)}" '
            f'src="data:image/png;base64,{data}">')


def _configuration(summary: dict) -> str:
    rows = [(k, summary.get(k)) for k in ('world', 'simulator', 'algorithm', 'seed',
                                          'budget_s', 'target_success', 'target_collision')]
    demos = summary.get('demonstrations') or {}
    if demos:
        rows.append(('demonstrations', f"{demos.get('episodes')} expert episodes "
                     f"({demos.get('transitions')} transitions)"))
    if summary.get('training_perturbation'):     # domain randomisation, or a fixed one
        rows.append(('training simulator perturbed', ', '.join(
            f'{k} {v}' for k, v in summary['training_perturbation'].items())
            + ' (evaluations clean)'))
    args = summary.get('demo_args') or {}
    for k in ('hidden', 'learning_starts', 'window', 'eval_episodes', 'unseen_episodes',
              'demo_noise', 'nice'):
        if k in args:
            rows.append((k, args[k]))
    body = ''.join(f'<tr><td>{html.escape(str(k))}</td><td>{html.escape(str(v))}</td></tr>'
                   for k, v in rows if v is not None)
    command = 'make demo' + (f" DEMO_ARGS=\"--name {args['name']} --seed {args['seed']}\""
                             if args else '')
    return (f'<h2>Configuration</h2><p>Command: <code>{html.escape(command)}</code> '
            '(all arguments in summary.json, <code>demo_args</code>)</p>'
            f'<table><tr><th>setting</th><th>value</th></tr>{body}</table>')


def _training(summary: dict) -> str:
    reached = summary.get('target_reached')
    verdict = ('<span class="verdict yes">target reached</span>' if reached else
               '<span class="verdict no">stopped by the time budget</span>')
    if reached is None:
        return ''
    return ('<h2>Training</h2><p>' + verdict + '</p><table><tr><th>figure</th><th>value</th>'
            '</tr><tr><td>training wall time</td>' + cell(summary, 'train_wall_s', 's')
            + '</tr><tr><td>environment steps</td>' + cell(summary, 'env_steps', 'int')
            + '</tr><tr><td>gradient steps</td>' + cell(summary, 'gradient_steps', 'int')
            + '</tr><tr><td>training episodes</td>' + cell(summary, 'train_episodes', 'int')
            + '</tr><tr><td>success, last training episodes</td>'
            + cell(summary, 'train_success_last_window') + '</tr></table>')


def _evaluations(summary: dict) -> str:
    rows = []
    for key, simulator in (('eval', summary.get('eval_simulator')),
                           ('cross_eval', _get(summary, 'cross_eval.simulator'))):
        if not simulator or not _get(summary, f'{key}.episodes'):
            continue
        rows.append(f'<tr><td>{html.escape(simulator)}'
                    + (' (trained in)' if key == 'eval' else ' (unchanged policy)') + '</td>'
                    + cell(summary, f'{key}.episodes', 'int')
                    + ''.join(cell(summary, f'{key}.{rate}') for rate, _ in RATES)
                    + cell(summary, f'{key}.spl', 'num')
                    + cell(summary, f'{key}.mean_steps', 'num1') + '</tr>')
    if not rows:
        return '<h2>Evaluation</h2><p>No evaluation finished.</p>'
    return ('<h2>Evaluation on held-out seeds (final policy, deterministic)</h2><table><tr>'
            '<th>simulator</th><th>episodes</th><th>success</th><th>collision</th>'
            '<th>timeout</th><th>SPL</th><th>mean steps</th></tr>' + ''.join(rows)
            + '</table>')


def _unseen(run: pathlib.Path, summary: dict) -> str:
    worlds = summary.get('unseen_worlds') or {}
    if not worlds:
        return ''

    def kinds(w: str) -> str:
        found = (worlds[w].get('collision_kinds') or {}).items()
        return html.escape(', '.join(f'{k} {n}' for k, n in found if n) or '-')
    rows = ''.join(f'<tr><td>{html.escape(w)}</td>'
                   + cell(summary, f'unseen_worlds.{w}.episodes', 'int')
                   + ''.join(cell(summary, f'unseen_worlds.{w}.{rate}') for rate, _ in RATES)
                   + f'<td>{kinds(w)}</td></tr>' for w in worlds)
    failures = ''.join(
        '<figure>' + _image(run / 'trajectories' / f['file'], f"{w}: {f['outcome']} seed "
                            f"{f['seed']}") + f"<figcaption>{html.escape(w)}: "
        f"{html.escape(f['outcome'])}, seed {f['seed']}</figcaption></figure>"
        for w, f in ((w, worlds[w].get('failure')) for w in worlds) if f)
    plans = {w.get('plan', 'none') for w in worlds.values()} - {'none'}
    made_on = {'scans': "the robot's own scans", 'map': "the world's map"}
    along = ''.join(f', steered along plans made on {made_on.get(p, html.escape(p))} (demo '
                    '--eval-plan)' for p in sorted(plans))
    return ('<h2>World families not trained on</h2><p>Same policy, simulator core, '
            f'held-out seeds{along}; collisions by kind: what the robot hit and how '
            '(learning/collisions.py).</p><table><tr><th>world</th><th>episodes</th>'
            '<th>success</th><th>collision</th><th>timeout</th><th>collisions by kind</th>'
            '</tr>' + rows + '</table>' + ('<h3>The first failure in each family</h3>'
                                           + failures if failures else ''))


def _robustness(run: pathlib.Path, summary: dict) -> str:
    found = summary.get('robustness') or {}
    levels = found.get('levels') or {}
    if not levels:
        return ''
    sims = list(levels)
    order = [(name, i) for name, by in levels[sims[0]].items() for i in by]
    head = ''.join(f'<th>{html.escape(s)} success</th><th>collision</th>' for s in sims)
    rows = ''
    for name, i in order:
        first = levels[sims[0]][name][i]
        level = '-' if name == 'clean' else f"{first['value']:g} {first['unit']}"
        rows += (f'<tr><td>{html.escape(name)}</td><td>{html.escape(level)}</td><td>'
                 f"{'realistic' if first['realistic'] else ''}</td>" + ''.join(
                     cell(summary, f'robustness.levels.{s}.{name}.{i}.{rate}')
                     for s in sims for rate in ('success_rate', 'collision_rate')) + '</tr>')
    met = found.get('realistic_levels_met')
    return ('<h2>Robustness</h2><p>The final policy with a robot\'s sensor noise, delays and '
            f"dynamics, {found.get('episodes', '?')} held-out seeds per level in "
            f"{html.escape(str(found.get('world', '')))}, simulator cores "
            '(<code>robustness</code>, robustness.json). The clean and realistic levels '
            f"{'all meet' if met else 'do not all meet'} 90 % success and 3 % collision.</p>"
            '<table><tr><th>perturbation</th><th>level</th><th></th>' + head + '</tr>' + rows
            + '</table>' + _image(run / 'robustness.png', 'success at each level', 'curve'))


def _examples(run: pathlib.Path, summary: dict) -> str:
    examples = summary.get('examples') or []
    if not examples:
        return ''
    parts = []
    for title, wanted in (('Successes', ('goal',)), ('Failures', None)):
        shown = [e for e in examples if (e['outcome'] in wanted if wanted
                                         else e['outcome'] != 'goal')]
        figures = ''.join(
            '<figure>' + _image(run / 'trajectories' / e['file'], f"{e['outcome']} "
                                f"seed {e['seed']}") + f"<figcaption>{html.escape(e['outcome'])}"
            f", seed {e['seed']}</figcaption></figure>" for e in shown)
        parts.append(f'<h3>{title}</h3>' + (figures or '<p>none among the evaluation '
                                                       'episodes</p>'))
    return '<h2>Episodes</h2>' + ''.join(parts)


def _time_to_skill(run: pathlib.Path, summary: dict) -> str:
    marks = summary.get('rolling_success_reached_s') or {}
    if not marks:
        return ''
    rows = ''.join(f'<tr><td>{html.escape(m)}</td>'
                   + cell(summary, f'rolling_success_reached_s.{m}', 's') + '</tr>'
                   for m in marks)
    text = ('<h2>Time to skill</h2><p>Wall seconds from the start of training until the '
            'success rate of the last training episodes first reached each mark '
            '(- = not reached).</p><table><tr><th>success</th><th>reached after</th></tr>'
            + rows + '</table>')
    bench = run.parent / 'time_to_skill.json'
    try:
        measured = json.loads(bench.read_text()) if bench.exists() else {}
    except ValueError:
        measured = {}
    if (measured.get('config') or {}).get('name') == run.name:
        systems = [(name, measured[name].get('time_to') or {}) for name in ('rl_nav', 'sb3_sac')
                   if isinstance(measured.get(name), dict)]
        head = ''.join(f'<th>{html.escape(name)}</th>' for name, _ in systems)
        rows = ''.join(
            f'<tr><td>{html.escape(m)}</td>' + ''.join(
                f'<td>{"-" if t.get(m) is None else f"{t[m]:.0f} s"}</td>' for _, t in systems)
            + '</tr>' for m in marks)
        text += ('<p>Held-out evaluations every '
                 f"{measured['config'].get('every', '?')} s on "
                 f"{measured['config'].get('eval_episodes', '?')} seeds, from "
                 '<code>make bench-skill</code> (runs/time_to_skill.json):</p>'
                 f'<table><tr><th>success</th>{head}</tr>{rows}</table>')
    return text


def render(run) -> str:
    """The page for run folder `run` (summary.json must exist)."""
    run = pathlib.Path(run)
    summary = json.loads((run / 'summary.json').read_text())
    when = datetime.datetime.fromtimestamp((run / 'summary.json').stat().st_mtime)
    title = f'rl_nav run {run.name}'
    return ('<!DOCTYPE html><html lang="en"><head><meta charset="utf-8">'
            f'<title>{html.escape(title)}</title><style>{STYLE}</style></head><body>'
            f'<h1>{html.escape(title)}</h1><p class="sub">'
            f"{html.escape(str(summary.get('algorithm', '')).upper())}"
            f" in {html.escape(str(summary.get('world', '')))}, written "
            f"{when:%Y-%m-%d %H:%M}</p>"
            + _training(summary) + _evaluations(summary)
            + '<h2>Learning curve</h2>' + _image(run / 'learning_curve.png', 'learning curve',
                                                 'curve')
            + _unseen(run, summary) + _robustness(run, summary) + _examples(run, summary)
            + _time_to_skill(run, summary)
            + _configuration(summary) + '</body></html>')


def write_report(run) -> pathlib.Path:
    """Write <run>/report.html atomically; its path."""
    run = pathlib.Path(run)
    page = render(run)
    path = run / 'report.html'
    fd, tmp = tempfile.mkstemp(dir=run, prefix='report.', suffix='.tmp')
    with os.fdopen(fd, 'w', encoding='utf-8') as f:
        f.write(page)
    os.chmod(tmp, 0o644)
    os.replace(tmp, path)
    return path


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('run', help='run folder (with summary.json)')
    args = ap.parse_args(sys.argv[1:] if argv is None else argv)
    if not (pathlib.Path(args.run) / 'summary.json').exists():
        print(f'report: {args.run}/summary.json not found (run make demo first)',
              file=sys.stderr)
        return 2
    print(write_report(args.run))
    return 0


if __name__ == '__main__':
    sys.exit(main())
