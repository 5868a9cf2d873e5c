#!/usr/bin/env python3
"""FetchReach: how much each off-policy algorithm depends on its hyper-parameters (issue #32,
point 3, the course's DDPG / TD3 / SAC question), and its tuned variant.

For each of SAC, TD3 and DDPG with HER, an Optuna search (TPE, seeded per algorithm as
`make study` seeds its searches; stored in <out>/optuna/<algorithm>.db, so running again
resumes it) over the same space for all three: learning rate (1e-4 to 3e-3, log), discount
(0.9, 0.95, 0.98), minibatch (64, 128, 256) and target averaging (0.005, 0.02, 0.05); the
rest as benchmarks/fetch_reach.py (the zoo's settings). A trial trains --search-steps
environment steps (seed 0) and its final policy runs --search-episodes test episodes on
held-out reset seeds; the score is that success. Prints and writes <out>/sensitivity.md
(min / median / max over the trials) and <out>/sensitivity.png (a box per algorithm).
With --tuned-seeds, each algorithm's best trial then trains at fetch_reach.py's budget on
those seeds: cells `ours_<algorithm>_her_tuned_s<seed>.json` beside the zoo-settings ones,
so that `python benchmarks/fetch_reach.py --table-only` shows both.

    python benchmarks/fetch_reach_search.py --trials 8 --tuned-seeds 0,1,2
"""

from __future__ import annotations

import argparse
import json
import pathlib
import sys

import torch

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from fetch_reach import OFF_POLICY, ROOT, cell_name, run_ours, write_cell  # noqa: E402


def space(trial) -> dict:
    return {'learning_rate': trial.suggest_float('learning_rate', 1e-4, 3e-3, log=True),
            'gamma': trial.suggest_categorical('gamma', [0.9, 0.95, 0.98]),
            'batch_size': trial.suggest_categorical('batch_size', [64, 128, 256]),
            'tau': trial.suggest_categorical('tau', [0.005, 0.02, 0.05])}


def search(algorithm: str, out: pathlib.Path, trials: int, steps: int,
           episodes: int) -> dict:
    """Run (or resume) one algorithm's search up to `trials` trials (0: only read it);
    every finished trial's parameters and final success, in the shape study/report.py's
    sensitivity() reads; None while no trial has completed."""
    import optuna
    from rl_nav_tools.learning.study.search import sampler_settings

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    study = optuna.create_study(
        study_name=f'fetch_reach_{algorithm}', direction='maximize', load_if_exists=True,
        storage=f"sqlite:///{out / 'optuna' / f'{algorithm}.db'}",
        sampler=optuna.samplers.TPESampler(**sampler_settings(algorithm, trials)))

    budget = {'steps': steps, 'episodes': episodes}
    if study.user_attrs.get('budget', budget) != budget:
        raise SystemExit(f"fetch_reach_search: the stored {algorithm} search ran trials of "
                         f"{study.user_attrs['budget']}, not {budget}: another --out")
    study.set_user_attr('budget', budget)

    def objective(trial):
        curve = run_ours(algorithm, True, 0, steps, steps, episodes, tuned=space(trial),
                         quiet=True)
        trial.set_user_attr('success', curve[-1]['success'])
        print(f'  {algorithm} trial {trial.number}: {trial.params} -> '
              f"{curve[-1]['success']:.0%}", flush=True)
        return curve[-1]['success']

    done = len([t for t in study.trials if t.state.is_finished()])
    if trials > done:
        study.optimize(objective, n_trials=trials - done)
    if not any(t.state.name == 'COMPLETE' for t in study.trials):
        return None
    return {'algorithm': algorithm, 'best': study.best_trial.params,
            'value': study.best_value,
            'trial_results': [{'number': t.number, 'state': t.state.name,
                               'params': t.params, 'success': t.user_attrs.get('success')}
                              for t in study.trials if t.state.is_finished()]}


def main(argv=None):
    from rl_nav_tools.learning.study.report import (
        plot_sensitivity, sensitivity, sensitivity_markdown)
    p = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    p.add_argument('--algorithms', default=','.join(OFF_POLICY))
    p.add_argument('--trials', type=int, default=8, help='trials a search')
    p.add_argument('--search-steps', type=int, default=4_000)
    p.add_argument('--search-episodes', type=int, default=50)
    p.add_argument('--tuned-seeds', default='', help='e.g. 0,1,2: train the best trials')
    p.add_argument('--steps', type=int, default=8_000, help='a tuned run (fetch_reach.py)')
    p.add_argument('--eval-every', type=int, default=2_000)
    p.add_argument('--episodes', type=int, default=100)
    p.add_argument('--out', type=pathlib.Path, default=ROOT / 'runs' / 'fetch_reach')
    args = p.parse_args(argv)
    algorithms = args.algorithms.split(',')
    for algorithm in algorithms:
        if algorithm not in OFF_POLICY:
            p.error(f'--algorithms: {algorithm!r} is not one of {", ".join(OFF_POLICY)}')
    (args.out / 'optuna').mkdir(parents=True, exist_ok=True)
    torch.set_num_threads(1)
    # this run's algorithms searched; the others' stored searches (another process may
    # run them beside this one) read, so that the table always shows every one there is
    searches = [search(a, args.out, args.trials if a in algorithms else 0,
                       args.search_steps, args.search_episodes)
                for a in OFF_POLICY
                if a in algorithms or (args.out / 'optuna' / f'{a}.db').exists()]
    searches = [s for s in searches if s is not None]
    rows = sensitivity(searches)
    title = (f'FetchReach, HER: final success of each trial ({args.search_steps:,} steps, '
             f'{args.search_episodes} test episodes)')
    plot_sensitivity(rows, args.out / 'sensitivity.png', title)
    text = (f'# {title}\n\n' + sensitivity_markdown(rows) + '\nBest trials:\n\n'
            + ''.join(f"- {s['algorithm']}: `{json.dumps(s['best'])}` ({s['value']:.0%})\n"
                      for s in searches))
    (args.out / 'sensitivity.md').write_text(text)
    (args.out / 'sensitivity.json').write_text(json.dumps(searches, indent=1))
    print(text)
    for seed in (int(s) for s in args.tuned_seeds.split(',') if s):
        for s in (s for s in searches if s['algorithm'] in algorithms):
            path = args.out / (cell_name('ours', s['algorithm'], True, seed, tuned=True)
                               + '.json')
            if path.exists():
                continue
            print(f'{path.stem}: {s["best"]}', flush=True)
            curve = run_ours(s['algorithm'], True, seed, args.steps, args.eval_every,
                             args.episodes, tuned=s['best'])
            write_cell(path, {'side': 'ours', 'algorithm': s['algorithm'], 'her': True,
                              'seed': seed, 'raw': False, 'tuned': s['best'],
                              'steps': args.steps, 'episodes': args.episodes,
                              'curve': curve})


if __name__ == '__main__':
    main()
