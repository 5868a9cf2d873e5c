"""study (make study, STUDY=quick): the reference study on the navigation task, in the core.

    study --preset quick --out runs/study

1. For each algorithm, an Optuna search of its main hyper-parameters (dense reward, no
   HER; TPE, median pruning; stored in <out>/optuna/<algorithm>.db, so running again
   resumes it), the best written to <out>/tuned/<algorithm>.yaml for
   `trainer_node --ros-args --params-file`.
2. Every variant (each algorithm with the dense and the sparse reward; SAC, TD3 and DDPG
   also with HER) trained with its algorithm's tuned parameters, for each seed (a seed of
   every variant first), for a fixed budget, evaluated on held-out seeds along the way
   (the final policy at the end). Each finished run is kept in <out>/runs/, so running
   again resumes there too (a kept run of other settings or parameters is an error).
3. <out>/study.md (the table with a 95 % interval per cell, each algorithm's sensitivity
   to its hyper-parameters: final success over its search's trials, and the tuned
   parameters), <out>/study.json (every curve and trial), <out>/curves_<algorithm>.png
   (success over steps, the spread over seeds shaded), <out>/sensitivity.png (a box per
   algorithm over its trials).
Runs go to --workers processes (one torch thread each).
"""

from __future__ import annotations

import argparse
import concurrent.futures
import json
import multiprocessing
import pathlib
import sys
import time

from rl_nav_agent.training.learner import ALGORITHMS

PRESETS = {
    # what make test runs: two algorithms, one seed, a few hundred updates
    'tiny': {'algorithms': ['sac', 'ppo'], 'rewards': ['dense'], 'seeds': 1, 'steps': 1200,
             'evals': 2, 'eval_episodes': 3, 'trials': 2, 'search_steps': 600,
             'search_evals': 2, 'demonstrations': 2,
             'base': {'learning_starts': 200, 'n_steps': 256, 'batch_size': 64,
                      'hidden': [32, 32]}},
    # make study STUDY=quick: within 30 minutes on two cores, also on a day the VM runs at
    # 0.7 of its speed (16,000 steps and 6,000-step searches at [128, 128] took 32.8 min on
    # such a day). [64, 64] costs 0.7 of [128, 128] per update; in the core, given 1.4x the
    # updates, it learned as well (docs/EXPERIMENTS.md)
    'quick': {'algorithms': list(ALGORITHMS), 'rewards': ['dense', 'sparse'], 'seeds': 2,
              'steps': 14_000, 'evals': 4, 'eval_episodes': 20, 'trials': 4,
              'search_steps': 5_000, 'search_evals': 2,
              'base': {'learning_starts': 1000, 'n_steps': 512, 'hidden': [64, 64]}},
    # make study STUDY=standard: make demo's configuration in the core (200 demonstrations,
    # 5-step returns, half of each minibatch from the demonstrations), the four algorithms
    # of the course, dense reward, off-policy ones also with HER; 3 seeds, the final policy
    # on 100 held-out seeds. 40,000 steps: in its 80,000-step runs of 2026-12-22 (seeds 0
    # and 1), SAC was at 98 / 97 %, TD3 at 89 / 94 % and DDPG at 93 % by 40,000 and no
    # better at 80,000 (docs/STUDY.md)
    'standard': {'algorithms': ['sac', 'td3', 'ddpg', 'ppo'], 'rewards': ['dense'],
                 'seeds': 3, 'steps': 40_000, 'evals': 4, 'eval_episodes': 100,
                 'trials': 4, 'search_steps': 20_000, 'search_evals': 2,
                 'demonstrations': 200,
                 'base': {'n_step': 5, 'demo_fraction': 0.5, 'hidden': [128, 128]}},
    # make study STUDY=full: hours
    'full': {'algorithms': list(ALGORITHMS), 'rewards': ['dense', 'sparse'], 'seeds': 3,
             'steps': 100_000, 'evals': 10, 'eval_episodes': 50, 'trials': 20,
             'search_steps': 30_000, 'search_evals': 3, 'base': {}},
}


def _tune(job):
    from rl_nav_tools.learning.study.search import tune
    algorithm, storage, preset = job
    return tune(algorithm, storage, preset['trials'], preset['search_steps'],
                preset['search_evals'], preset['eval_episodes'], base=preset['base'],
                demonstrations=preset.get('demonstrations', 0))


RUN_SETTINGS = ('steps', 'evals', 'eval_episodes', 'demonstrations', 'base')


def run_path(out: pathlib.Path, variant, seed: int) -> pathlib.Path:
    """Where a finished run is kept: <out>/runs/<algorithm>[_her]_<reward>_s<seed>.json."""
    her = '_her' if variant.her else ''
    return out / 'runs' / f'{variant.algorithm}{her}_{variant.reward}_s{seed}.json'


def run_settings(preset: dict) -> dict:
    """What a kept run must share with the study that would reuse it, as JSON holds it."""
    return json.loads(json.dumps({k: preset.get(k) for k in RUN_SETTINGS}))


def kept_run(path: pathlib.Path, preset: dict, tuned: dict):
    """The curve and wall time of a finished run kept at path, None if there is none;
    ValueError naming the file if it ran with other settings (the preset's run_settings) or
    other tuned parameters (as JSON holds them: the jobs' own)."""
    if not path.exists():
        return None
    cell, settings = json.loads(path.read_text()), run_settings(preset)
    if cell['settings'] != settings or cell['tuned'] != tuned:
        raise ValueError(f'{path} holds a run of settings {cell["settings"]} and parameters '
                         f'{cell["tuned"]}, not {settings} and {tuned}: remove it or choose '
                         'another --out')
    return cell['curve'], cell['took']


def _run(job):
    """One run (variant, seed), or the one kept from an earlier study in the same --out:
    each is written whole when it finishes, so a study stopped part way resumes there."""
    from rl_nav_tools.learning.study.runs import run
    variant, seed, preset, tuned, out = job
    path = run_path(out, variant, seed)
    kept = kept_run(path, preset, tuned)
    if kept is not None:
        return (variant, seed, *kept, True)
    every = max(preset['steps'] // preset['evals'], 1)
    t0 = time.monotonic()
    curve = run(variant, seed, preset['steps'], every, preset['eval_episodes'], tuned,
                demonstrations=preset.get('demonstrations', 0))
    took = round(time.monotonic() - t0, 1)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix('.tmp')          # whole or not at all
    tmp.write_text(json.dumps({'variant': variant.name, 'seed': seed,
                               'settings': run_settings(preset),
                               'tuned': tuned, 'curve': curve, 'took': took}, indent=1))
    tmp.replace(path)
    return variant, seed, curve, took, False


def _sensitivity_section(preset: dict, searches: list, tuned: dict, out: pathlib.Path) -> str:
    """Markdown of each algorithm's sensitivity and tuned parameters; sensitivity.png."""
    from rl_nav_tools.learning.study.report import (
        plot_sensitivity, sensitivity, sensitivity_markdown)
    spread = sensitivity(searches)
    plot_sensitivity(spread, out / 'sensitivity.png',
                     f"final success over each search's trials ({preset['search_steps']:,} "
                     'steps each)')
    tuned_md = '\n'.join(f'- {a}: `{json.dumps(p)}` (`tuned/{a}.yaml`)'
                         for a, p in tuned.items())
    return (f"## Sensitivity to the hyper-parameters ({preset['search_steps']:,} "
            f"steps a trial, {preset['eval_episodes']} held-out episodes)\n\n"
            + sensitivity_markdown(spread) + '\n## Tuned parameters\n\n' + tuned_md + '\n')


def _searches_report(out: pathlib.Path, name: str, preset: dict, searches: list,
                     tuned: dict, t0: float) -> int:
    """--searches-only: searches.md and searches.json, the sensitivity plot."""
    from rl_nav_tools.learning.study.report import sensitivity
    section = _sensitivity_section(preset, searches, tuned, out)
    ran = time.monotonic() - t0
    (out / 'searches.md').write_text(
        f'# Searches ({name}: {preset["trials"]} trials of {preset["search_steps"]:,} steps '
        f'per algorithm; {ran / 60:.1f} min this time)\n\n' + section)
    (out / 'searches.json').write_text(json.dumps(
        {'preset': name, 'settings': preset, 'searches': searches,
         'sensitivity': sensitivity(searches), 'tuned': tuned, 'ran_s': round(ran, 1)},
        indent=1))
    print(section)
    print(f'study: searches {ran / 60:.1f} min; {out}/searches.md, {out}/searches.json, '
          f'{out}/sensitivity.png, {out}/tuned/*.yaml')
    return 0


def main(argv=None) -> int:
    from rl_nav_tools.learning.study.report import (
        markdown, plot_curves, sensitivity, summarize)
    from rl_nav_tools.learning.study.runs import BASE, variants
    from rl_nav_tools.learning.study.search import write_params_yaml

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--preset', choices=sorted(PRESETS), default='quick')
    ap.add_argument('--out', default='runs/study')
    ap.add_argument('--workers', type=int, default=2)
    ap.add_argument('--algorithms', default='', help='comma-separated subset')
    ap.add_argument('--searches-only', action='store_true',
                    help='run (or resume) the searches only: the tuned files, the '
                         'sensitivity table and plot, no runs (searches.md)')
    args = ap.parse_args(sys.argv[1:] if argv is None else argv)
    preset = dict(PRESETS[args.preset])
    if args.algorithms:
        unknown = set(args.algorithms.split(',')) - set(ALGORITHMS)
        if unknown:
            ap.error(f"unknown algorithm(s) {sorted(unknown)}; known: {', '.join(ALGORITHMS)}")
        preset['algorithms'] = args.algorithms.split(',')
    out = pathlib.Path(args.out)
    (out / 'optuna').mkdir(parents=True, exist_ok=True)
    (out / 'tuned').mkdir(exist_ok=True)
    t0 = time.monotonic()
    pool = concurrent.futures.ProcessPoolExecutor(   # fresh interpreters: no torch state
        max_workers=args.workers, mp_context=multiprocessing.get_context('spawn'))
    with pool:
        searches = list(pool.map(_tune, [(a, out / 'optuna' / f'{a}.db', preset)
                                         for a in preset['algorithms']]))
        tuned = {}
        for s in searches:   # the run settings that differ from the defaults, and the found
            tuned[s['algorithm']] = write_params_yaml(
                out / 'tuned' / f"{s['algorithm']}.yaml", s['algorithm'],
                {**BASE, **preset['base'], **s['params']})
            print(f"study: tuned {s['algorithm']}: {s['params']} (score {s['value']}, "
                  f"{s['trials']} trials, {s['pruned']} pruned)", flush=True)
        if args.searches_only:
            return _searches_report(out, args.preset, preset, searches, tuned, t0)
        jobs = [(v, seed, preset, json.loads(json.dumps(   # tuned as a kept run holds it
                    {k: x for k, x in tuned[v.algorithm].items() if k != 'algorithm'})), out)
                for seed in range(preset['seeds'])        # a seed of every variant first
                for v in variants(preset['algorithms'], preset['rewards'])]
        for variant, seed, _, params, _ in jobs:      # a clash fails before any run
            try:
                kept_run(run_path(out, variant, seed), preset, params)
            except ValueError as exc:
                ap.error(str(exc))
        results, wall = {}, {}
        for variant, seed, curve, took, kept in pool.map(_run, jobs):
            results.setdefault(variant.name, []).append(curve)
            wall[f'{variant.name} seed {seed}'] = round(took, 1)
            source = f', kept in {run_path(out, variant, seed)}' if kept else ''
            print(f"study: {variant.name} seed {seed}: final success "
                  f"{curve[-1]['success']:.2f}, collision {curve[-1]['collision']:.2f} "
                  f'({took:.0f} s{source})', flush=True)
    rows = summarize(results, preset['eval_episodes'])
    table = markdown(rows, preset['steps'])
    section = _sensitivity_section(preset, searches, tuned, out)
    for algorithm in preset['algorithms']:
        mine = {n: c for n, c in results.items() if n.split(' ')[0].split('+')[0] == algorithm}
        plot_curves(mine, out / f'curves_{algorithm}.png',
                    f'{algorithm}: held-out success, {preset["seeds"]} seed(s)')
    ran = time.monotonic() - t0
    (out / 'study.md').write_text(
        f"# Study ({args.preset}: {preset['steps']:,} steps, {preset['seeds']} seed(s), "
        f"{preset['eval_episodes']} held-out episodes per evaluation; {ran / 60:.1f} min)\n\n"
        + table + '\n' + section)
    (out / 'study.json').write_text(json.dumps(
        {'preset': args.preset, 'settings': preset, 'rows': rows, 'searches': searches,
         'sensitivity': sensitivity(searches),
         'tuned': tuned, 'curves': results, 'wall_s': wall, 'ran_s': round(ran, 1)},
        indent=1))
    print(table)
    print(section)
    print(f'study: {ran / 60:.1f} min; {out}/study.md, {out}/study.json, '
          f'{out}/curves_*.png, {out}/sensitivity.png, {out}/tuned/*.yaml')
    return 0


if __name__ == '__main__':
    sys.exit(main())
