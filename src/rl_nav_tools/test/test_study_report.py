"""make study's outputs without a run: the 95 % interval per cell, the sensitivity table and
box plot over a search's trials."""

import numpy as np
import pytest

from rl_nav_tools.learning.study.report import (
    markdown, plot_sensitivity, sensitivity, sensitivity_markdown, summarize, wilson)


def test_wilson_interval_matches_the_textbook_values_and_stays_in_bounds():
    low, high = wilson(50, 100)
    assert low == pytest.approx(0.4038, abs=1e-3) and high == pytest.approx(0.5962, abs=1e-3)
    low, high = wilson(100, 100)        # all successes: not the empty interval [1, 1]
    assert high == pytest.approx(1.0) and low == pytest.approx(0.9630, abs=1e-3)
    assert wilson(0, 20)[0] == 0.0 and wilson(0, 20)[1] > 0.1
    assert wilson(270, 300)[1] - wilson(270, 300)[0] < wilson(9, 10)[1] - wilson(9, 10)[0]
    with pytest.raises(ValueError):
        wilson(0, 0)


def test_each_cell_carries_the_interval_of_all_its_final_episodes():
    curve = lambda s: [{'steps': 100, 'success': 0.0, 'collision': 0.0},  # noqa: E731
                       {'steps': 200, 'success': s, 'collision': 0.1}]
    rows = summarize({'sac (dense)': [curve(0.9), curve(0.8), curve(1.0)]}, episodes=100)
    assert rows[0]['success_mean'] == pytest.approx(0.9)
    assert rows[0]['success_ci95'] == pytest.approx(wilson(270, 300))
    line = markdown(rows, 200).splitlines()[2]
    low, high = wilson(270, 300)
    assert f'{100 * low:.0f}-{100 * high:.0f} %' in line and '90 % ± 8' in line


def test_sensitivity_spans_the_completed_trials_and_counts_the_pruned(tmp_path):
    searches = [
        {'algorithm': 'ddpg', 'trial_results': [
            {'state': 'COMPLETE', 'success': 0.1}, {'state': 'COMPLETE', 'success': 0.9},
            {'state': 'PRUNED', 'success': None, 'last_steps': 10_000, 'last_score': 0.47},
            {'state': 'COMPLETE', 'success': 0.4}]},
        {'algorithm': 'ppo', 'trial_results': [{'state': 'PRUNED', 'success': None}]}]
    rows = sensitivity(searches)
    assert rows[0]['trials'] == 4 and rows[0]['completed'] == 3
    assert (rows[0]['min'], rows[0]['median'], rows[0]['max']) == (0.1, 0.4, 0.9)
    assert rows[1]['completed'] == 0 and rows[1]['median'] is None
    assert rows[0]['pruned'] == [(10_000, 0.47)] and rows[1]['pruned'] == [(None, None)]
    table = sensitivity_markdown(rows)
    assert ('| ddpg | 4 (3) | 10 % | 40 % | 90 % | 80 points | score 0.47 at 10,000 steps |'
            in table)
    assert '| ppo | 1 (0) | - | - | - | - | stopped before reporting |' in table
    plot_sensitivity(rows, tmp_path / 's.png', 'trials')
    assert (tmp_path / 's.png').stat().st_size > 5_000
    assert np.isfinite(rows[0]['median'])
