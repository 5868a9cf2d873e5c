"""make study's pieces that need no ROS process: the search's sampler settings, its pruning
and the sparse variants' reward."""

import optuna

from rl_nav_agent.nodes.trainer_params import PARAMS
from rl_nav_common.param_table import defaults
from rl_nav_tools.learning.study import search
from rl_nav_tools.learning.study.search import sampler_settings, space, tune


def first_points(algorithm: str, trials: int) -> list[dict]:
    """The first `trials` points TPE offers an algorithm's search (a constant objective)."""
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    study = optuna.create_study(
        direction='maximize',
        sampler=optuna.samplers.TPESampler(**sampler_settings(algorithm, trials)))
    points = []
    for _ in range(trials):
        trial = study.ask()
        points.append(space(trial, algorithm))
        study.tell(trial, 0.0)
    return points


def test_searches_of_the_same_space_start_from_different_points():
    # SAC, TD3 and DDPG share the off-policy space; with one sampler seed for all they were
    # offered the same points
    sac, td3, ddpg = (first_points(a, 4) for a in ('sac', 'td3', 'ddpg'))
    assert sac[0] != td3[0] and sac[0] != ddpg[0] and td3[0] != ddpg[0]
    assert first_points('sac', 4) == sac          # and each is reproducible


def test_short_searches_still_get_tpe_trials():
    assert sampler_settings('sac', 4)['n_startup_trials'] == 2
    assert sampler_settings('sac', 1)['n_startup_trials'] == 1
    assert sampler_settings('sac', 20)['n_startup_trials'] == 10   # Optuna's default
    assert sampler_settings('sac', 4, seed=1)['seed'] == sampler_settings('sac', 4)['seed'] + 1


def test_a_trial_is_pruned_halfway_at_most_never_at_its_final_evaluation(
        tmp_path, monkeypatch):
    """The search's training runs replaced by a table of curves (the unit under test is
    the pruning): a trial behind the median halfway is stopped there, and one behind it
    only at its final evaluation keeps its result (it was pruned there until 2026-12-22,
    its finished result dropped from the sensitivity table)."""
    curves = iter([(0.6, 0.8), (0.6, 0.9), (0.7, 0.1), (0.1, 0.9)])     # halfway, final

    def fake_run(variant, seed, steps, every, episodes, tuned, on_point, demonstrations):
        points = [{'steps': every * (i + 1), 'success': s, 'collision': 0.0}
                  for i, s in enumerate(next(curves))]
        for point in points:
            on_point(point)
        return points
    monkeypatch.setattr(search, 'run', fake_run)
    result = tune('sac', tmp_path / 'sac.db', trials=4, steps=10, evals=2, eval_episodes=5)
    states = [(t['state'], t['success'], t.get('last_steps')) for t in result['trial_results']]
    assert states == [('COMPLETE', 0.8, 10), ('COMPLETE', 0.9, 10), ('COMPLETE', 0.1, 10),
                      ('PRUNED', None, 5)]
    assert result['trial_results'][3]['last_success'] == 0.1


def test_sparse_variants_penalise_a_collision_more_than_never_arriving():
    from rl_nav_agent.core.task import SPARSE_COLLISION_PENALTY, TaskConfig
    from rl_nav_agent.nodes.agent_params import task_config
    from rl_nav_tools.learning.study.runs import Variant, agent_params, trainer_params
    dense = task_config(agent_params(Variant('sac', False, 'dense')))
    sparse = task_config(agent_params(Variant('sac', True, 'sparse')))
    assert dense.collision_penalty == TaskConfig().collision_penalty and dense.reward == 'dense'
    # the agent's penalty (HER relabels with the reward layout its transitions carry), at
    # least the discounted cost of never arriving at the trainer's default discount
    assert sparse.collision_penalty == SPARSE_COLLISION_PENALTY and sparse.reward == 'sparse'
    assert sparse.reward_layout.endswith('c100s0.01')
    assert SPARSE_COLLISION_PENALTY >= 1.0 / (1.0 - defaults(PARAMS)['gamma']) - 1e-6
    # HER keeps the run's n-step returns, as trainer_node does (its copies are one-step)
    for her in (True, False):
        assert trainer_params(Variant('sac', her, 'dense'))['n_step'] == \
            defaults(PARAMS)['n_step']
        assert trainer_params(Variant('td3', her, 'sparse'), {'n_step': 3})['n_step'] == 3
