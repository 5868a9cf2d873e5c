"""make demo's --agent-param and --trainer-param: agent_node parameters for training, every
evaluation, the demonstrations and the core's unseen-world evaluation, trainer_node
parameters for training (no ROS here: the parsing and the
configurations derived from it)."""

import math

import pytest

from rl_nav_tools.run.demo import agent_configs, agent_overrides, eval_overrides, parse
from rl_nav_tools.run.demo import RANDOMISATION, ros_params, sim_overrides, trained_overrides
from rl_nav_tools.run.demo import trained_world, trainer_overrides, unseen_plan


def test_agent_params_are_parsed_typed_and_passed_on():
    args = parse(['--agent-param', 'motion_scale:=0.5',
                  '--agent-param', 'max_linear_velocity:=0.25',
                  '--agent-param', 'max_steps:=300'])
    assert args.agent_overrides == {'motion_scale': 0.5, 'max_linear_velocity': 0.25,
                                    'max_steps': 300}
    obs_cfg, task_cfg = agent_configs(args.agent_overrides)
    assert obs_cfg.motion_scale == 0.5 and obs_cfg.dim == 85  # 20 sectors x 2, 5, 2 x 20 speeds
    assert task_cfg.max_linear_velocity == 0.25 and task_cfg.max_steps == 300
    assert ros_params(args.agent_overrides) == [
        '-p', 'motion_scale:=0.5',
        '-p', 'max_linear_velocity:=0.25', '-p', 'max_steps:=300']
    assert agent_configs({})[0].dim == 45 and parse([]).agent_overrides == {}
    off = parse(['--agent-param', 'passage_radius:=0'])               # the layout before
    assert agent_configs(off.agent_overrides)[0].dim == 25
    assert agent_configs({})[0].passage_radius == 0.2


def test_the_demo_sees_the_front_270_degrees():
    assert agent_configs(parse([]).agent_overrides)[0].fov == pytest.approx(1.5 * math.pi)
    with pytest.raises(SystemExit):                     # measured and not kept: gone
        parse(['--agent-param', 'sector_fov:=6.283185307179586'])


def test_eval_only_uses_the_observation_the_run_was_trained_with():
    old_run = {'demo_args': {'agent_overrides': {}}}            # agent_node's defaults then
    tf_run = {'demo_args': {'agent_overrides': {'motion_scale': 0.5}}}
    assert trained_overrides(parse(['--eval-only']), old_run) == {}
    assert trained_overrides(parse(['--eval-only']), tf_run) == {'motion_scale': 0.5}
    given = parse(['--eval-only', '--agent-param', 'motion_scale:=1'])
    assert trained_overrides(given, tf_run) == {'motion_scale': 1}   # what was asked for
    assert trained_overrides(parse(['--eval-only']), {}) == {}       # no summary
    # runs that recorded the arc, retired since: the arc agent_node always has evaluates
    # unchanged; another arc cannot be evaluated as trained, and says so
    arc = {'demo_args': {'agent_overrides': {'sector_fov': 1.5 * math.pi, 'scan_history': 0,
                                             'motion_scale': 0.5}}}
    assert trained_overrides(parse(['--eval-only']), arc) == {'motion_scale': 0.5}
    full = {'demo_args': {'agent_overrides': {'sector_fov': 2 * math.pi}}}
    with pytest.raises(ValueError, match='sector_fov, which agent_node no longer has'):
        trained_overrides(parse(['--eval-only']), full)
    history = {'demo_args': {'agent_overrides': {'scan_history': 2}}}
    with pytest.raises(ValueError, match='scan_history, which agent_node no longer has'):
        trained_overrides(parse(['--eval-only']), history)


def test_an_unknown_or_mistyped_agent_param_is_refused_with_the_reason():
    with pytest.raises(ValueError, match='known: '):
        agent_overrides(['use_rese:=true'])
    with pytest.raises(ValueError, match='takes a bool'):
        agent_overrides(['use_reset:=3'])
    with pytest.raises(ValueError, match='NAME:=VALUE'):
        agent_overrides(['use_reset=true'])
    assert agent_overrides(['goal_tolerance:=1']) == {'goal_tolerance': 1.0}   # int as float
    with pytest.raises(ValueError, match='minimum'):       # the table's range, as the node's
        agent_overrides(['goal_tolerance:=-1'])
    with pytest.raises(SystemExit):
        parse(['--agent-param', 'nope:=1'])


def test_trainer_params_are_parsed_typed_checked_and_passed_on():
    args = parse(['--trainer-param', 'demo_fraction:=0.5',
                  '--trainer-param', 'her:=true'])
    assert args.trainer_overrides == {'demo_fraction': 0.5, 'her': True}
    assert ros_params(args.trainer_overrides) == [
        '-p', 'demo_fraction:=0.5', '-p', 'her:=true']
    assert parse([]).trainer_overrides == {}
    with pytest.raises(ValueError, match='trainer_node parameter'):
        trainer_overrides(['demo_fractio:=0.5'])
    with pytest.raises(ValueError, match='maximum'):       # the trainer's own range
        trainer_overrides(['demo_fraction:=1.5'])
    with pytest.raises(ValueError, match='the demo sets it'):   # --hidden's
        trainer_overrides(['hidden:=[64, 64]'])
    with pytest.raises(SystemExit):
        parse(['--trainer-param', 'seed:=3'])


def test_the_training_simulators_params_and_the_randomisation_preset():
    assert parse([]).sim_overrides == {}              # a clean training simulator by default
    args = parse(['--randomise', 'realistic', '--sim-param', 'command_latency:=2'])
    assert args.sim_overrides == {**RANDOMISATION['realistic'], 'command_latency': 2}
    assert args.sim_overrides['randomise_perturbations'] is True
    # each simulator's own table: velocity_time_constant is kinematic_sim's alone
    assert sim_overrides(['velocity_time_constant:=0.2'], 'kinematic_sim') == {
        'velocity_time_constant': 0.2}
    with pytest.raises(ValueError, match='sim_node parameter'):
        sim_overrides(['velocity_time_constant:=0.2'], 'sim_node')
    with pytest.raises(ValueError, match='maximum'):
        sim_overrides(['lidar_dropout:=2'], 'sim_node')
    with pytest.raises(ValueError, match='the demo sets it'):
        sim_overrides(['world:=maze'], 'sim_node')
    with pytest.raises(SystemExit):
        parse(['--sim-param', 'seed:=3'])
    # every preset value is one the simulators take
    for sim in ('sim_node', 'kinematic_sim'):
        items = [f'{k}:={str(v).lower()}' for k, v in RANDOMISATION['realistic'].items()]
        assert sim_overrides(items, sim) == RANDOMISATION['realistic']


def test_a_stop_rule_of_no_windows_is_refused_before_anything_starts(capsys):
    assert parse([]).hold_windows == 2
    with pytest.raises(SystemExit):
        parse(['--hold-windows', '0'])
    assert '--hold-windows (0) must be at least 1' in capsys.readouterr().err


def test_the_motion_option_reaches_the_observation_the_demo_builds():
    args = parse(['--agent-param', 'motion_scale:=0.5'])
    obs_cfg, _ = agent_configs(args.agent_overrides)
    assert obs_cfg.motion_scale == 0.5
    assert obs_cfg.dim == 20 * 4 + 5 and obs_cfg.layout.endswith('m0.5lw0.2')
    with pytest.raises(ValueError, match='minimum'):
        agent_overrides(['motion_scale:=-1'])
    with pytest.raises(SystemExit):                     # measured and not kept: gone
        parse(['--agent-param', 'scan_history:=2'])


def test_evaluation_only_parameters_leave_training_alone(capsys):
    """--eval-agent-param: the recipe trains without evasion and is evaluated with it."""
    args = parse(['--agent-param', 'motion_scale:=0.5',
                  '--eval-agent-param', 'evasion_horizon:=2.5'])
    assert args.agent_overrides == {'motion_scale': 0.5}              # training, demos
    assert args.eval_agent_overrides == {'motion_scale': 0.5, 'evasion_horizon': 2.5}
    trained, evaluated = agent_configs(args.agent_overrides), agent_configs(
        args.eval_agent_overrides)
    assert trained[1].evasion_horizon == 0.0 and evaluated[1].evasion_horizon == 2.5
    assert trained[0] == evaluated[0]                                  # the same inputs
    assert parse([]).eval_agent_overrides == {}
    # --eval-only: the training run's parameters, then the evaluation's on top
    run = {'demo_args': {'agent_overrides': {'motion_scale': 0.5, 'trail_radius': 2.0}}}
    again = parse(['--eval-only', '--eval-agent-param', 'evasion_horizon:=2.5'])
    assert eval_overrides(trained_overrides(again, run), {'evasion_horizon': 2.5}) == {
        'motion_scale': 0.5, 'trail_radius': 2.0, 'evasion_horizon': 2.5}
    with pytest.raises(SystemExit):      # a policy is never fed inputs it was not trained on
        parse(['--eval-agent-param', 'motion_scale:=0.5'])
    err = capsys.readouterr().err
    assert '--eval-agent-param motion_scale: changes the observation' in err
    with pytest.raises(ValueError, match='trail_radius'):
        eval_overrides({'motion_scale': 0.5}, {'trail_radius': 2.0, 'evasion_horizon': 1.0})


def test_eval_only_evaluates_in_the_world_the_run_trained_in():
    """A run trained on the mix is re-evaluated on the mix unless --world says otherwise."""
    assert parse([]).world == 'random_obstacles'
    assert parse(['--world', 'mixed']).world == 'mixed'
    again = parse(['--eval-only'])
    assert trained_world(again, {'world': 'mixed'}) == 'mixed'
    assert trained_world(again, {}) == 'random_obstacles'          # a run before summaries
    assert trained_world(parse(['--eval-only', '--world', 'maze']), {'world': 'mixed'}) == 'maze'


def test_the_unseen_worlds_plan_option_and_its_lookahead(capsys):
    """--eval-plan: NavTask's plan options for the unseen-world evaluation, at the agent's
    plan_lookahead (its default, or --eval-agent-param's); refused where plans are off."""
    assert unseen_plan(parse([])) == {}
    on_scans = parse(['--eval-plan', 'scans'])
    assert unseen_plan(on_scans) == {'plan_source': 'scans', 'plan_lookahead': 1.5}
    longer = parse(['--eval-plan', 'map', '--eval-agent-param', 'plan_lookahead:=3.0'])
    assert unseen_plan(longer) == {'plan_source': 'map', 'plan_lookahead': 3.0}
    with pytest.raises(SystemExit):
        parse(['--eval-plan', 'scans', '--eval-agent-param', 'plan_lookahead:=0'])
    assert '--eval-plan scans needs a plan_lookahead above 0' in capsys.readouterr().err
    with pytest.raises(SystemExit):
        parse(['--eval-plan', 'costmap'])
