"""The hyper-parameter search: an Optuna study per algorithm (TPE sampler, median pruner on
the intermediate evaluations), stored in SQLite so that a search stopped half way resumes
where it was; the best trial's parameters are written as a parameters YAML for
`trainer_node --ros-args --params-file`."""

from __future__ import annotations

import pathlib
import zlib

import yaml

from rl_nav_agent.training.learner import OFF_POLICY
from rl_nav_tools.learning.study.runs import Variant, run, trainer_params


def space(trial, algorithm: str) -> dict:
    """Each algorithm's main hyper-parameters (trainer_node's names)."""
    p = {'learning_rate': trial.suggest_float('learning_rate', 1e-4, 3e-3, log=True),
         'gamma': trial.suggest_categorical('gamma', [0.95, 0.98, 0.99])}
    if algorithm in OFF_POLICY:
        p['batch_size'] = trial.suggest_categorical('batch_size', [64, 128, 256])
        p['n_step'] = trial.suggest_categorical('n_step', [1, 3, 5])
        p['tau'] = trial.suggest_categorical('tau', [0.005, 0.01, 0.02])
    else:
        p['n_steps'] = trial.suggest_categorical('n_steps', [256, 512, 1024, 2048])
    if algorithm == 'ppo':
        p['epochs'] = trial.suggest_categorical('epochs', [3, 5, 10])
    if algorithm in ('trpo', 'qprop'):
        p['max_kl'] = trial.suggest_float('max_kl', 0.003, 0.05, log=True)
    if algorithm == 'qprop':
        p['qprop_eta'] = trial.suggest_categorical('qprop_eta', ['conservative', 'aggressive'])
    return p


def sampler_settings(algorithm: str, trials: int, seed: int = 0) -> dict:
    """TPE's seed and start-up trials for one algorithm's search. The seed differs per
    algorithm (a stable hash of its name), so that searches with the same space do not
    start from the same random points; half the trials (at most Optuna's default 10, at
    least 1) are random start-up trials, so that a short search still gets TPE trials."""
    return {'seed': seed + zlib.crc32(algorithm.encode()) % 100_000,
            'n_startup_trials': max(1, min(10, trials // 2))}


def tune(algorithm: str, storage: pathlib.Path, trials: int, steps: int, evals: int,
         eval_episodes: int, seed: int = 0, base: dict | None = None,
         demonstrations: int = 0) -> dict:
    """Run (or resume) the search of one algorithm; returns the best trial's parameters
    and value (final held-out success, collisions as a tie-break) and every trial's state,
    parameters and final success and collision (None for a pruned trial), and where it last
    reported (last_report: for a pruned trial, how it stood when it was stopped)."""
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    study = optuna.create_study(
        study_name=f'rl_nav_{algorithm}', storage=f'sqlite:///{storage}', load_if_exists=True,
        direction='maximize',
        sampler=optuna.samplers.TPESampler(**sampler_settings(algorithm, trials, seed)),
        pruner=optuna.pruners.MedianPruner(n_startup_trials=2, n_warmup_steps=1))
    done = len([t for t in study.trials if t.state.is_finished()])

    def objective(trial):
        tuned = {**(base or {}), **space(trial, algorithm)}
        every = max(steps // evals, 1)

        def report(point):
            trial.report(point['success'] - 0.5 * point['collision'], point['steps'])
            trial.set_user_attr('last_success', point['success'])
            # the final evaluation is the trial's result: never pruned (until 2026-12-22 a
            # trial below the median there was, and its finished result dropped)
            if point['steps'] < steps and trial.should_prune():
                raise optuna.TrialPruned()
        final = run(Variant(algorithm), seed, steps, every, eval_episodes, tuned,
                    on_point=report, demonstrations=demonstrations)[-1]
        trial.set_user_attr('success', final['success'])
        trial.set_user_attr('collision', final['collision'])
        return final['success'] - 0.5 * final['collision']

    if trials > done:
        study.optimize(objective, n_trials=trials - done)
    best = study.best_trial
    return {'algorithm': algorithm, 'value': round(best.value, 4), 'params': best.params,
            'trials': len(study.trials),
            'pruned': len([t for t in study.trials
                           if t.state == optuna.trial.TrialState.PRUNED]),
            'trial_results': [{'number': t.number, 'state': t.state.name, 'params': t.params,
                               'success': t.user_attrs.get('success'),
                               'collision': t.user_attrs.get('collision'),
                               **last_report(t)}
                              for t in study.trials if t.state.is_finished()]}


def last_report(trial) -> dict:
    """Where a trial last reported: its steps, score (success - 0.5 x collision) and
    held-out success then (None where the trial predates the record); {} if it never
    did."""
    if not trial.intermediate_values:
        return {}
    steps = max(trial.intermediate_values)
    return {'last_steps': steps, 'last_score': trial.intermediate_values[steps],
            'last_success': trial.user_attrs.get('last_success')}


def write_params_yaml(path: pathlib.Path, algorithm: str, tuned: dict) -> dict:
    """The tuned parameters as trainer_node's parameters file (checked against its table);
    returns what was written."""
    p = trainer_params(Variant(algorithm), tuned)
    written = {'algorithm': algorithm, **{k: p[k] for k in sorted(tuned)}}
    path.write_text(f'# make study: tuned {algorithm} (trainer_node --ros-args --params-file '
                    f'{path.name})\n' + yaml.safe_dump({'/**': {'ros__parameters': written}},
                                                       sort_keys=False))
    return written
