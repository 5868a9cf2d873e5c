"""make demo's program, shortened: trains through the real nodes (in a randomised
simulator), evaluates in a clean one of the same kind and in the other one, and can
re-evaluate a run folder without training."""

import json
import shutil

import pytest
from pagecheck import check_page
from rosharness import RosProcess

from rl_nav_agent.core.observation import ObservationConfig
from rl_nav_agent.training.tensorboard_log import read_scalars
from rl_nav_tools.run import demo

pytestmark = [pytest.mark.ros, pytest.mark.alone]


@pytest.fixture(scope='module')
def short_run(tmp_path_factory):
    """One short demo for both tests: trained in a randomised simulator with 3
    demonstrations, toward a target any policy meets (success >= 0, collisions <= 100 %)
    so it stops early, evaluated in clean simulators of both kinds and in every family."""
    runs = tmp_path_factory.mktemp('demo')
    demo = RosProcess('rl_nav_tools', 'demo', args=[
        '--runs', str(runs), '--name', 'short', '--budget', '300', '--eval-episodes', '2',
        '--learning-starts', '200', '--hidden', '32,32', '--progress-every', '1',
        '--demonstrations', '3', '--unseen-episodes', '2', '--randomise', 'realistic',
        '--target-success', '0', '--target-collision', '1', '--window', '5',
        '--hold-windows', '2', '--validate-episodes', '5'])
    assert demo.wait(timeout=400) == 0, demo.output()[-3000:]
    # as trained: the first test's re-evaluation rewrites summary.json
    return runs, demo.output(), json.loads((runs / 'short' / 'summary.json').read_text())


def test_demo_trains_evaluates_in_both_simulators_and_reevaluates(short_run):
    tmp_path, output, summary = short_run
    run = tmp_path / 'short'
    assert summary['training_perturbation']['randomise_perturbations'] is True
    assert summary['training_sim_params']['command_latency'] == 1
    starts = [line for line in (run / 'logs' / 'sim.log').read_text().splitlines()
              if 'simulating' in line or 'kinematic simulator in' in line]
    assert len(starts) == 3 and "perturbed: {'lidar_noise_fraction'" in starts[0], starts
    assert not any('perturbed' in line for line in starts[1:]), starts   # clean evaluations
    assert summary['simulator'] == 'sim_node' and summary['env_steps'] > 200
    assert summary['gradient_steps'] > 0
    assert summary['demonstrations']['episodes'] == 3       # made inside the budget
    assert summary['demonstrations']['transitions'] > 0
    assert list((run / 'demonstrations').glob('*/metadata.yaml'))
    assert 'kept' in (run / 'logs' / 'trainer.log').read_text()
    assert set(summary['rolling_success_reached_s']) == {'80%', '90%', '95%'}
    assert summary['eval']['episodes'] == 2
    assert summary['cross_eval']['simulator'] == 'kinematic_sim'
    assert summary['cross_eval']['episodes'] == 2
    cross = json.loads((run / 'cross_eval.json').read_text())
    assert cross['collision_signal'] == 'contact topic'
    assert summary['eval']['plan_steered'] == cross['plan_steered'] == 0.0   # no planner
    assert cross['seeds'] == json.loads((run / 'eval.json').read_text())['seeds'] == \
        [1_000_000, 1_000_001]                                 # the same held-out episodes
    for name in ('checkpoint.pt', 'metrics.csv', 'learning_curve.png', 'trajectory.png'):
        assert (run / name).stat().st_size > 0, name
    assert list((run / 'eval_bag').glob('*/metadata.yaml'))
    assert 'the same policy, unchanged, in kinematic_sim' in output
    assert set(summary['unseen_worlds']) == {'maze', 'warehouse', 'moving_obstacles', 'office',
                                             'forest', 'crowd'}
    assert all(w['episodes'] == 2 for w in summary['unseen_worlds'].values())
    assert all(sum(w['collision_kinds'].values()) == round(w['collision_rate'] * 2)
               for w in summary['unseen_worlds'].values())
    # neither evasion nor the shield is on: no command was changed; no plan steered it
    assert all(w['commands_changed'] == 0.0 for w in summary['unseen_worlds'].values())
    assert all(w['plan'] == 'none' and w['plan_steered'] == 0.0
               for w in summary['unseen_worlds'].values())
    for w in summary['unseen_worlds'].values():        # a picture of a failure per family
        assert (w['failure'] is None) == (w['success_rate'] == 1.0), w
        if w['failure']:
            assert w['failure']['outcome'] in ('collision', 'timeout')
            assert (run / 'trajectories' / w['failure']['file']).stat().st_size > 0
    assert summary['examples'] and all((run / 'trajectories' / e['file']).stat().st_size
                                       for e in summary['examples'])
    assert summary['demo_args']['seed'] == 0
    observed = summary['observation']          # the policy's input, as trained
    assert observed['layout'] == observed['trained_layout'] == ObservationConfig().layout
    assert observed['dim'] == ObservationConfig().dim and observed['config']['sectors'] == 20
    keys, _ = check_page(run, summary, tmp_path / 'report.png')     # headless Chromium
    assert {'eval.success_rate', 'cross_eval.collision_rate',
            'unseen_worlds.maze.success_rate', 'env_steps'} <= keys
    scalars = read_scalars(run / 'tensorboard')          # TensorBoard's own reader
    for tag in ('charts/success_rate', 'charts/updates_per_second', 'losses/critic_loss',
                'losses/actor_loss', 'losses/alpha', 'losses/entropy', 'losses/q'):
        assert scalars.get(tag), (tag, sorted(scalars))
    assert max(step for step, _ in scalars['losses/critic_loss']) <= summary['env_steps']
    for key, sim in (('eval', 'sim_node'), ('cross_eval', 'kinematic_sim')):
        for rate in ('success_rate', 'collision_rate'):
            assert scalars[f'eval/{sim}/{rate}'] == [
                (summary['env_steps'], pytest.approx(summary[key][rate]))]

    again = RosProcess('rl_nav_tools', 'demo', args=[
        '--runs', str(tmp_path), '--name', 'short', '--eval-only', '--eval-episodes', '2',
        '--sim', 'kinematic_sim', '--cross-eval', 'none', '--unseen-episodes', '0',
        '--eval-agent-param', 'evasion_horizon:=2.5', '--eval-plan', 'scans'])
    assert again.wait(timeout=300) == 0, again.output()[-3000:]
    after = json.loads((run / 'summary.json').read_text())
    assert 'eval_agent_params' in summary and not summary['eval_agent_params']
    # as the node read them: --eval-plan's lockstep plan waiting added
    assert after['eval_agent_params'] == {'evasion_horizon': 2.5, 'plan_timeout': 1.5,
                                          'plan_wait': 0.3}
    assert 'evaluations add the agent parameters plan_timeout:=1.5, plan_wait:=0.3, ' \
        'evasion_horizon:=2.5' in again.output()
    # planner_node on the robot's own scans beside the evaluation, and its plans steered
    assert 'planning on /scan' in (run / 'logs' / 'planner.log').read_text()
    assert after['eval']['plan_steered'] > 0.5, after['eval']
    assert after['env_steps'] == summary['env_steps']          # training figures kept
    assert after['eval_simulator'] == 'kinematic_sim' and after['eval']['episodes'] == 2
    assert 'unseen_worlds' not in after                   # not redone: no stale figures
    missing = RosProcess('rl_nav_tools', 'demo', args=[
        '--runs', str(tmp_path), '--name', 'nothing_here', '--eval-only'])
    assert missing.wait(timeout=120) != 0
    assert 'nothing_here/checkpoint.pt to evaluate' in missing.output()


def test_the_unseen_worlds_are_driven_along_plans_on_the_robots_own_scans(short_run, tmp_path):
    """--eval-plan scans: the short run's policy in every family, steered along plans made
    on nothing but its own scans (the demo's function, in this process)."""
    runs, _, _ = short_run
    run = tmp_path / 'planned'
    run.mkdir()
    shutil.copy(runs / 'short' / 'checkpoint.pt', run / 'checkpoint.pt')
    args = demo.parse(['--unseen-episodes', '1', '--eval-plan', 'scans',
                       '--eval-agent-param', 'plan_lookahead:=2.0'])
    summary = {}
    demo.evaluate_unseen(run, args, summary)
    worlds = json.loads((run / 'unseen_worlds.json').read_text())
    assert worlds == summary['unseen_worlds'] and len(worlds) == 6
    for w in worlds.values():
        assert w['plan'] == 'scans' and w['plan_lookahead'] == 2.0 and w['episodes'] == 1
        assert 0.5 < w['plan_steered'] <= 1.0, w      # the plan, not the goal, was shown


def test_demo_stops_early_only_once_the_target_holds_in_two_disjoint_windows(short_run):
    """The target any policy meets: the demo must stop early, and not before two windows
    of 5 training episodes have both held it."""
    _, output, summary = short_run
    assert summary['target_reached'] is True, summary
    assert summary['hold_windows'] == 2
    # two disjoint windows of 5, counted from the first weights the trainer sent on: the
    # agent's random actions before them do not count towards the target
    assert summary['train_episodes_of_trained_policies'] >= 10, summary
    assert summary['train_episodes'] >= summary['train_episodes_of_trained_policies']
    # and the trainer's latest weights passed the validation check once, then it stopped
    [check] = summary['validation']['checks']
    assert summary['validation']['episodes'] == 5 and check['passed'], summary['validation']
    assert check['policy_version'] >= 1
    assert 'demo: validation of policy v' in output
    assert summary['train_wall_s'] < 300
    assert '(target reached)' in output
