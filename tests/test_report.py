"""rl_nav_tools.run.report: the run's HTML page, opened in a real headless Chromium (Debian's
package, over the DevTools protocol): it renders with no console error, shows the figures
of summary.json exactly, embeds its pictures and links to nothing outside itself."""

import json

import pytest
from pagecheck import check_page

from rl_nav_agent.training.metrics import MetricsLog, plot_learning_curve
from rl_nav_tools.run.report import main as report_main
from rl_nav_tools.run.rendering import render_record
from rl_nav_tools.run.report import write_report

CLEAN = {'value': 0.0, 'unit': '', 'success_rate': 0.97, 'collision_rate': 0.01,
         'timeout_rate': 0.02, 'realistic': False}
SLIP = {'value': 0.1, 'unit': 'of the command', 'success_rate': 0.93, 'collision_rate': 0.04,
        'timeout_rate': 0.03, 'realistic': True}
SUMMARY = {
    'world': 'random_obstacles', 'algorithm': 'sac', 'simulator': 'sim_node', 'seed': 3,
    'eval_simulator': 'sim_node', 'budget_s': 600.0, 'target_success': 0.95,
    'target_collision': 0.03, 'train_wall_s': 377.4, 'target_reached': True,
    'rolling_success_reached_s': {'80%': 132.4, '90%': 197.4, '95%': None},
    'train_episodes': 858, 'train_success_last_window': 0.96, 'env_steps': 110651,
    'gradient_steps': 52868,
    'eval': {'episodes': 100, 'success_rate': 0.89, 'collision_rate': 0.07,
             'timeout_rate': 0.04, 'spl': 0.8427, 'mean_steps': 134.12},
    'cross_eval': {'simulator': 'kinematic_sim', 'episodes': 100, 'success_rate': 0.72,
                   'collision_rate': 0.21, 'timeout_rate': 0.07, 'spl': 0.69,
                   'mean_steps': 134.05},
    'unseen_worlds': {'maze': {'episodes': 100, 'success_rate': 0.58,
                               'collision_rate': 0.03, 'timeout_rate': 0.39,
                               'collision_kinds': {'still obstacle': 2, 'moving obstacle': 0,
                                                   'struck from behind': 0,
                                                   'struck while stopped': 1},
                               'plan': 'scans', 'plan_lookahead': 1.5, 'plan_steered': 0.97,
                               'failure': {'seed': 1_000_004, 'outcome': 'timeout',
                                           'file': 'unseen_maze_timeout_1000004.png'}}},
    'demo_args': {'name': 'r', 'seed': 3, 'hidden': '128,128'},
    'training_perturbation': {'randomise_perturbations': True, 'wheel_slip': 0.1},
    'robustness': {'episodes': 100, 'world': 'random_obstacles', 'realistic_levels_met': False,
                   'levels': {sim: {'clean': {'0': CLEAN}, 'wheel_slip': {'0': SLIP}}
                              for sim in ('sim_node', 'kinematic_sim')}},
}


def test_report_shows_the_summarys_figures_in_a_real_browser(tmp_path):
    run = tmp_path / 'r'
    run.mkdir()
    (run / 'summary.json').write_text(json.dumps(SUMMARY))
    log = MetricsLog(run / 'metrics.csv')
    for k in range(1, 6):
        log.write({'env_steps': k * 1000, 'episodes': k * 10, 'success_rate': k / 6,
                   'collision_rate': 0.5 / k, 'mean_return': k})
    log.close()
    plot_learning_curve(run / 'metrics.csv', run / 'learning_curve.png',
                        [(5000, 0.89, 0.07, 'sim_node')])
    render_record('maze', 1_000_004, [(0.5, 0.5, 0.0), (1.0, 0.8, 0.3)], (3.0, 3.0),
                  run / 'trajectories' / 'unseen_maze_timeout_1000004.png')
    write_report(run)
    keys, headings = check_page(run, SUMMARY, tmp_path / 'report.png')
    for key in ('eval.success_rate', 'eval.collision_rate', 'cross_eval.success_rate',
                'cross_eval.collision_rate', 'eval.spl', 'unseen_worlds.maze.success_rate',
                'rolling_success_reached_s.80%', 'train_wall_s', 'env_steps',
                'robustness.levels.kinematic_sim.wheel_slip.0.collision_rate'):
        assert key in keys, key
    assert 'rolling_success_reached_s.95%' not in keys      # not reached: shown as '-'
    assert any('not trained on' in h for h in headings) and 'Robustness' in headings
    page = (run / 'report.html').read_text()
    assert ('training simulator perturbed</td><td>randomise_perturbations True, wheel_slip 0.1'
            ' (evaluations clean)') in page
    assert '<td>still obstacle 2, struck while stopped 1</td>' in page
    assert "held-out seeds, steered along plans made on the robot's own scans" in page
    # a picture of the first failure of each family, embedded
    assert '<h3>The first failure in each family</h3>' in page
    assert '<figcaption>maze: timeout, seed 1000004</figcaption>' in page
    assert 'alt="maze: timeout seed 1000004" src="data:image/png;base64,' in page


def test_report_of_a_run_without_cross_or_unseen_evaluation(tmp_path):
    run = tmp_path / 'bare'
    run.mkdir()
    summary = {k: SUMMARY[k] for k in ('world', 'algorithm', 'eval_simulator', 'eval')}
    (run / 'summary.json').write_text(json.dumps(summary))
    write_report(run)
    text = (run / 'report.html').read_text()
    assert 'learning_curve.png missing' in text and 'not trained on' not in text
    assert 'training simulator perturbed' not in text
    assert 'data-key="eval.success_rate"' in text and 'cross_eval' not in text


def test_report_command_names_a_missing_run(tmp_path, capsys):
    assert report_main([str(tmp_path / 'nothing')]) == 2
    assert 'summary.json not found' in capsys.readouterr().err


@pytest.fixture(autouse=True)
def _chromium_is_installed():
    from rl_nav_harness.browser import find_chromium
    assert find_chromium(), 'Chromium missing: scripts/setup_browser.sh installs it'
