"""demo (make demo): train SAC through a simulator + agent_node + trainer_node, then evaluate.

Starts the three executables with the launcher, prints a progress line every few seconds,
stops at a rolling success target (held in disjoint windows: stop_rule.py) or a time
budget, evaluates the checkpoint on held-out seeds in the training simulator and then,
unchanged, in the other one (sim_node <-> kinematic_sim: other physics, other lidar), and
leaves a run folder:

    runs/<name>/checkpoint.pt  metrics.csv  learning_curve.png  eval.json  cross_eval.json
                trajectory.png  summary.json  eval_bag/ (rosbag2, MCAP)  logs/<process>.log
                tensorboard/ (the trainer's curves and the evaluations: tensorboard --logdir)
                unseen_worlds.json  trajectories/ (successes and failures)  report.html
                demonstrations/ (the expert's bag, made first, inside the budget)

--eval-only re-evaluates an existing run folder's checkpoint without training.
"""

from __future__ import annotations

import argparse
import collections
import json
import os
import pathlib
import random
import sys
import time

import rclpy
from rclpy.qos import QoSProfile, ReliabilityPolicy

from rl_nav_agent.core.observation import ObservationConfig
from rl_nav_common.episodes import VALIDATION_EPISODES
from rl_nav_common.qos import LATCHED
from rl_nav_msgs.msg import EpisodeResult, PolicyWeights, TrainingStats
from rl_nav_sim.environment.world import FAMILIES
from rl_nav_tools.run.evaluate import render_examples, render_first, run_evaluation, table
from rl_nav_tools.run.launcher import Launcher
from rl_nav_tools.run.stop_rule import StopRule
from rl_nav_tools.run.stop_validation import ValidationGate

STREAM = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
SIMULATORS = ('sim_node', 'kinematic_sim')
PLAN_CHOICES = ('none', 'scans', 'map')      # --eval-plan: planner_node's map_source, or none
# --eval-plan: the evaluating agent beside planner_node in lockstep: a plan older than a
# replan period and a half (planner_node's replan_period, 1 s) is stale, and a step waits up
# to 0.3 wall s (under the simulators' lockstep_timeout) for a fresh one (core/plan_wait.py)
PLAN_EVAL_PARAMS = {'plan_timeout': 1.5, 'plan_wait': 0.3}
PLAN_EVAL_TEXT = ', '.join(f'{k}:={v}' for k, v in PLAN_EVAL_PARAMS.items())
DEFAULT_WORLD = 'random_obstacles'
# agent_node parameters that runs before 2026-12-22 recorded in summary.json, and the value
# agent_node now always has: such a run evaluates unchanged when it used that value
# agent parameters measured and not kept, at the value agent_node always has now
RETIRED_AGENT_PARAMS = {'sector_fov': ObservationConfig.fov, 'scan_history': 0}
THRESHOLDS = (0.8, 0.9, 0.95)     # rolling success marks whose first time summary.json gives
# trainer_node parameters the demo sets from its own arguments (or must own: the run folder,
# the clock, the demonstrations it made)
DEMO_OWNED_TRAINER_PARAMS = frozenset({'run_dir', 'seed', 'hidden', 'learning_starts',
                                       'use_sim_time', 'demonstration_bags'})
DEMO_OWNED_SIM_PARAMS = frozenset({'world', 'seed', 'publish_contact'})
# --randomise realistic: the training simulator's domain randomisation (docs/ROBUSTNESS.md),
# each episode's levels drawn between none and these (rl_nav_sim/perturbation.py): about
# the "realistic" levels of the robustness table, where a simulator parameter can carry
# them. The evaluations run a clean simulator.
RANDOMISATION = {'realistic': {
    'randomise_perturbations': True, 'lidar_noise_fraction': 0.02, 'lidar_dropout': 0.05,
    'lidar_yaw_error': 0.035, 'command_latency': 1, 'acceleration_limit': 1.0,
    'wheel_slip': 0.1, 'period_jitter': 0.1}}


def parse(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--name', default='demo', help='run folder name under --runs')
    ap.add_argument('--runs', default='runs', help='parent folder of run folders')
    ap.add_argument('--world', default=None, help='a family or world file (default '
                    "random_obstacles; with --eval-only, the run's own, from its summary.json)")
    ap.add_argument('--sim', default='sim_node', choices=SIMULATORS,
                    help='simulator to train in (both are in rl_nav_sim)')
    ap.add_argument('--cross-eval', default='other', choices=('other', 'none'),
                    help="also evaluate in the other simulator ('none' to skip)")
    ap.add_argument('--budget', type=float, default=600.0, help='training wall seconds')
    ap.add_argument('--target-success', type=float, default=0.95,
                    help='stop early when the success rate of the last --window training '
                    'episodes of a trained policy (version >= 1) reaches this')
    ap.add_argument('--target-collision', type=float, default=0.03,
                    help='... and its collision rate is at most this')
    ap.add_argument('--window', type=int, default=100)
    ap.add_argument('--hold-windows', type=int, default=2,
                    help='stop early only when the target holds in this many disjoint '
                    'windows in a row (1 = the first window that holds it)')
    ap.add_argument('--validate-episodes', type=int, default=VALIDATION_EPISODES,
                    help='before stopping early, the latest weights must meet the target '
                    'with their mean action on this many validation seeds (in the simulator '
                    'core; as many as the held-out evaluation by default; 0 = stop on the '
                    'training windows alone)')
    ap.add_argument('--validate-wait', type=int, default=None,
                    help='training episodes after a failed validation before the next '
                    '(default: --window)')
    ap.add_argument('--eval-episodes', type=int, default=100)
    ap.add_argument('--unseen-episodes', type=int, default=100,
                    help='held-out episodes per world family not trained on, evaluated in '
                    'the simulator core after the ROS evaluations; 0 = skip')
    ap.add_argument('--eval-plan', default='none', choices=PLAN_CHOICES,
                    help='every evaluation steers the policy along global plans (the '
                    "agent's plan_lookahead, from --eval-agent-param or its default): "
                    "'scans' made on the robot's own scans (no map), 'map' on the world's "
                    'map; planner_node with that map_source runs beside the ROS evaluations '
                    f'(the agent with {PLAN_EVAL_TEXT} unless given), the same code in the '
                    "core's family table; 'none' drives for the goal")
    ap.add_argument('--seed', type=int, default=0)
    ap.add_argument('--hidden', default='128,128', help='hidden layer widths')
    ap.add_argument('--nice', type=int, default=5, help='lower the CPU priority of sim and '
                    'agent by this much, so the learner gets the cores it needs')
    ap.add_argument('--learning-starts', type=int, default=2000)
    ap.add_argument('--demonstrations', type=int, default=200,
                    help='expert demonstration episodes made first (inside the budget) and '
                    'given to the trainer as demonstration_bags; 0 = none')
    ap.add_argument('--demo-noise', type=float, default=0.1,
                    help='action noise std of the demonstrations')
    ap.add_argument('--demo-workers', type=int, default=2,
                    help='processes that make the demonstrations (nothing else runs yet; '
                    'the bag is the same for any number)')
    ap.add_argument('--agent-param', action='append', default=[], metavar='NAME:=VALUE',
                    help="an agent_node parameter for training and every evaluation, e.g. "
                    "motion_scale:=0.5 (repeatable); the demonstrations and the core's "
                    'unseen-world evaluation use the same observation and task; --eval-only '
                    "takes the training run's (its summary.json) unless given here")
    ap.add_argument('--eval-agent-param', action='append', default=[], metavar='NAME:=VALUE',
                    help='an agent_node parameter for the evaluations only, on top of '
                    "--agent-param (or, with --eval-only, the training run's), e.g. "
                    'evasion_horizon:=2.5 for a policy trained without evasion (repeatable; '
                    'recorded in summary.json); not one that changes the observation')
    ap.add_argument('--trainer-param', action='append', default=[], metavar='NAME:=VALUE',
                    help='a trainer_node parameter, e.g. demo_fraction:=0.5 (repeatable; '
                    'recorded in summary.json); not those the demo sets: '
                    f"{', '.join(sorted(DEMO_OWNED_TRAINER_PARAMS))}")
    ap.add_argument('--sim-param', action='append', default=[], metavar='NAME:=VALUE',
                    help='a parameter of the training simulator (--sim), e.g. '
                    'command_latency:=1 (repeatable; recorded in summary.json); every '
                    f"evaluation runs a clean one. Not those the demo sets: "
                    f"{', '.join(sorted(DEMO_OWNED_SIM_PARAMS))}")
    ap.add_argument('--randomise', default='none', choices=('none', *RANDOMISATION),
                    help='domain randomisation in the training simulator: realistic = '
                    + ', '.join(f'{k}:={v}' for k, v in RANDOMISATION['realistic'].items())
                    + ' (--sim-param overrides any of them)')
    ap.add_argument('--progress-every', type=float, default=5.0, help='seconds')
    ap.add_argument('--trainer-start-timeout', type=float, default=120.0,
                    help='seconds to wait for the trainer to subscribe to transitions '
                    'before the agent starts')
    ap.add_argument('--fresh', action='store_true', help="ignore an existing checkpoint "
                    "(and remake the run folder's demonstrations)")
    ap.add_argument('--eval-only', action='store_true', help='no training: evaluate the '
                    "run folder's checkpoint (in --sim, then the other simulator)")
    args = ap.parse_args(argv)
    if args.window < 1 or args.hold_windows < 1:   # refused now, not after the demonstrations
        ap.error(f'--window ({args.window}) and --hold-windows ({args.hold_windows}) must be '
                 'at least 1')
    if args.demo_workers < 1:
        ap.error(f'--demo-workers must be at least 1, got {args.demo_workers}')
    if not 0 <= args.validate_episodes <= VALIDATION_EPISODES or (
            args.validate_wait is not None and args.validate_wait < 0):
        ap.error(f'--validate-episodes ({args.validate_episodes}) must be in '
                 f'[0, {VALIDATION_EPISODES}] and --validate-wait ({args.validate_wait}) '
                 'at least 0')
    if args.world is None and not args.eval_only:
        args.world = DEFAULT_WORLD
    try:
        args.agent_overrides = agent_overrides(args.agent_param)
        args.eval_agent_overrides = with_plans(args, eval_overrides(
            args.agent_overrides, agent_overrides(args.eval_agent_param)))
        args.trainer_overrides = trainer_overrides(args.trainer_param)
        args.sim_overrides = {**RANDOMISATION.get(args.randomise, {}),
                              **sim_overrides(args.sim_param, args.sim)}
    except ValueError as exc:
        ap.error(str(exc))
    if args.eval_plan != 'none' and plan_lookahead(args.eval_agent_overrides) <= 0:
        ap.error(f'--eval-plan {args.eval_plan} needs a plan_lookahead above 0 (the agent '
                 'ignores plans at 0)')
    return args


def plan_lookahead(overrides: dict) -> float:
    """The plan lookahead of agent_node run with these parameter overrides (m)."""
    from rl_nav_agent.nodes.agent_params import PARAMS
    from rl_nav_common.param_table import defaults
    return float({**defaults(PARAMS), **overrides}['plan_lookahead'])


def unseen_plan(args) -> dict:
    """NavTask's plan options of the unseen-world evaluation ({} without --eval-plan)."""
    if args.eval_plan == 'none':
        return {}
    return {'plan_source': args.eval_plan,
            'plan_lookahead': plan_lookahead(args.eval_agent_overrides)}


def with_plans(args, overrides: dict) -> dict:
    """The evaluations' agent parameters with --eval-plan's (PLAN_EVAL_PARAMS) where not
    given."""
    return {**PLAN_EVAL_PARAMS, **overrides} if args.eval_plan != 'none' else overrides


def start_planner(launcher, args, run: pathlib.Path):
    """--eval-plan: planner_node (map_source scans or map) for the ROS evaluations, up
    before the evaluating agent drives."""
    launcher.start('planner', 'rl_nav_agent', 'planner_node',
                   ros_args=['-p', f'map_source:={args.eval_plan}'])
    log = run / 'logs' / 'planner.log'
    deadline = time.monotonic() + 60.0
    while not (log.exists() and 'planning on' in log.read_text(errors='replace')):
        if time.monotonic() > deadline or not launcher.running('planner'):
            raise RuntimeError(f'planner_node did not start; see {log}')
        time.sleep(0.2)


def trained_world(args, summary: dict) -> str:
    """--eval-only: the world to evaluate in. --world if given, else the one the run was
    trained in (its summary.json; a run without one: the default)."""
    return args.world or summary.get('world') or DEFAULT_WORLD


def trained_overrides(args, summary: dict) -> dict:
    """--eval-only: the agent parameters to evaluate with. Those the training run used (its
    summary's demo_args; a run without them used agent_node's defaults), unless
    --agent-param gave any: a policy is evaluated with the observation it was trained on."""
    if args.agent_param or 'demo_args' not in summary:
        return args.agent_overrides
    return summary_overrides(summary)


def eval_overrides(trained: dict, extra: dict) -> dict:
    """The agent parameters the evaluations run with: the trained ones and --eval-agent-param
    on top. ValueError if those change the observation: the policy would read inputs it was
    not trained on."""
    merged = {**trained, **extra}
    before, after = agent_configs(trained)[0], agent_configs(merged)[0]
    if after != before:
        changed = sorted(k for k in extra if agent_configs({**trained, k: extra[k]})[0] != before)
        raise ValueError(f"--eval-agent-param {', '.join(changed)}: changes the observation "
                         f'({before.layout} -> {after.layout}); the policy is evaluated with '
                         'the inputs it was trained on: give it to --agent-param to train with it')
    return merged


def summary_overrides(summary: dict) -> dict:
    """The agent parameters a run was trained with, from its summary.json (a run without
    them used agent_node's defaults). ValueError for a run trained with a parameter value
    that agent_node no longer offers: it cannot be evaluated as it was trained."""
    given = dict(summary.get('demo_args', {}).get('agent_overrides', {}))
    for name, fixed in RETIRED_AGENT_PARAMS.items():
        if name in given and abs(float(given.pop(name)) - fixed) > 1e-9:
            raise ValueError(
                f'this run was trained with the agent parameter {name}, which agent_node no '
                f'longer has (it is always {fixed:g} now): evaluate it at the commit it was '
                'trained with (docs/EXPERIMENTS.md)')
    return given


def param_overrides(items, params, node: str) -> dict:
    """{name: value} of 'name:=value' parameters of a node's table (values read as YAML, as
    ros2 run's -p does); ValueError naming an unknown parameter or a malformed item."""
    import yaml
    from rl_nav_common.param_table import check_value, defaults
    known, entries = defaults(params), {q.name: q for q in params}
    flag = {'agent_node': '--agent-param', 'trainer_node': '--trainer-param'}.get(
        node, '--sim-param')
    out = {}
    for item in items:
        name, sep, text = item.partition(':=')
        if not sep or name not in known:
            raise ValueError(f'{flag} {item!r}: expected NAME:=VALUE with a {node} '
                             f"parameter (known: {', '.join(sorted(known))})")
        value = yaml.safe_load(text)
        if isinstance(known[name], float) and isinstance(value, int):
            value = float(value)
        if type(value) is not type(known[name]):
            raise ValueError(f'{flag} {item!r}: {name} takes a '
                             f'{type(known[name]).__name__}, got {text!r}')
        check_value(entries[name], value)          # its range and choices, as the node does
        out[name] = value
    return out


def agent_overrides(items) -> dict:
    """param_overrides of agent_node's parameters."""
    from rl_nav_agent.nodes.agent_params import PARAMS
    return param_overrides(items, PARAMS, 'agent_node')


def trainer_overrides(items) -> dict:
    """param_overrides of trainer_node's parameters, less those the demo sets itself."""
    from rl_nav_agent.nodes.trainer_params import PARAMS
    out = param_overrides(items, PARAMS, 'trainer_node')
    owned = sorted(set(out) & DEMO_OWNED_TRAINER_PARAMS)
    if owned:
        raise ValueError(f"--trainer-param {', '.join(owned)}: the demo sets "
                         f"{'it' if len(owned) == 1 else 'them'} (see --help: --seed, "
                         '--hidden, --learning-starts, --demonstrations)')
    return out


def sim_overrides(items, simulator: str) -> dict:
    """param_overrides of the training simulator's parameters, less those the demo sets."""
    if simulator == 'sim_node':
        from rl_nav_sim.nodes.sim_params import PARAMS
    else:
        from rl_nav_sim.nodes.kinematic_params import PARAMS
    out = param_overrides(items, PARAMS, simulator)
    owned = sorted(set(out) & DEMO_OWNED_SIM_PARAMS)
    if owned:
        raise ValueError(f"--sim-param {', '.join(owned)}: the demo sets "
                         f"{'it' if len(owned) == 1 else 'them'} (--world, --seed)")
    return out


def start_sim(launcher, simulator: str, args, overrides: dict | None = None):
    """(Re)start the simulator process 'sim': the run's world and seed, the contact topic
    where the simulator needs it to report collisions, and `overrides` (training only)."""
    if launcher.running('sim'):
        launcher.stop('sim')
    launcher.start('sim', 'rl_nav_sim', simulator, ros_args=[
        '-p', f'world:={args.world}', '-p', f'seed:={args.seed}', *CONTACT_ARGS[simulator],
        *ros_params(overrides or {})], nice=args.nice)


def agent_configs(overrides: dict):
    """(ObservationConfig, TaskConfig) of the agent run with these parameter overrides."""
    from rl_nav_agent.nodes.agent_params import PARAMS, observation_config, task_config
    from rl_nav_common.param_table import defaults
    table = {**defaults(PARAMS), **overrides}
    return observation_config(table), task_config(table)


def run_configs(run: pathlib.Path):
    """(ObservationConfig, TaskConfig) a demo run folder's policy was trained with (its
    summary.json's agent parameters; a run without them used agent_node's defaults)."""
    return agent_configs(summary_overrides(
        json.loads((pathlib.Path(run) / 'summary.json').read_text())))


def observation_record(obs_cfg, trained_layout: str) -> dict:
    """summary.json's record of the policy's input: every ObservationConfig field, its
    size and layout string, and the layout the trainer stamped on the checkpoint (the one
    its transitions carried; '' if it was never stated)."""
    import dataclasses
    return {'config': dataclasses.asdict(obs_cfg), 'dim': obs_cfg.dim,
            'layout': obs_cfg.layout, 'trained_layout': trained_layout}


def ros_params(overrides: dict) -> list[str]:
    """The overrides as -p arguments (JSON is YAML, which -p reads)."""
    return [a for name, value in overrides.items() for a in ('-p', f'{name}:={json.dumps(value)}')]


class Monitor:
    """Listens to episode results and training statistics from the test process."""

    def __init__(self, window: int):
        self.context = rclpy.Context()
        rclpy.init(args=[], context=self.context)   # demo's own arguments are not ROS's
        self.node = rclpy.create_node('demo_monitor', context=self.context)
        self.executor = rclpy.executors.SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.results = collections.deque(maxlen=window)   # of trained policies only
        self.episodes = 0            # training (exploring) episodes, all policy versions
        self.trained_episodes = 0    # of those, played by a policy the trainer sent (v >= 1)
        self.stats = None
        self.weights = None          # the last PolicyWeights the trainer sent
        self.node.create_subscription(EpisodeResult, 'episode_results', self._on_result,
                                      STREAM)
        self.node.create_subscription(TrainingStats, 'training_stats',
                                      lambda m: setattr(self, 'stats', m), STREAM)
        self.node.create_subscription(PolicyWeights, 'policy_weights',
                                      lambda m: setattr(self, 'weights', m), LATCHED)

    def _on_result(self, msg):
        if msg.deterministic:
            return
        self.episodes += 1
        if msg.policy_version >= 1:   # random actions before the first weights are no test
            self.trained_episodes += 1
            self.results.append(msg.outcome)

    def rate(self, outcome) -> float:
        return self.results.count(outcome) / len(self.results) if self.results else 0.0

    def spin_for(self, seconds: float):
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=min(0.1, max(deadline - time.monotonic(), 0)))

    def wait_for_subscriber(self, topic: str, count: int, timeout: float) -> bool:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.node.count_subscribers(topic) >= count:
                return True
            self.spin_for(0.1)
        return False

    def close(self):
        self.node.destroy_node()
        rclpy.shutdown(context=self.context)


# Both simulators report physical contact, so that a collision is the same event in both
# evaluations (without a contact topic the agent would count a scan range under
# collision_distance, 2 cm from the robot's edge, as one).
CONTACT_ARGS = {'sim_node': [], 'kinematic_sim': ['-p', 'publish_contact:=true']}


def cross_evaluate(launcher, simulator: str, args, run: pathlib.Path) -> dict:
    """Swap the simulator for `simulator` and evaluate the checkpoint there, on the same
    held-out seeds (both simulators build the same room, start and goal from a seed)."""
    start_sim(launcher, simulator, args)
    result, _ = run_evaluation(run / 'checkpoint.pt', args.eval_episodes,
                               timeout=max(300.0, args.eval_episodes * 10.0),
                               overrides=args.eval_agent_overrides, args=[])
    result['simulator'] = simulator
    result['collision_signal'] = 'contact topic'
    (run / 'cross_eval.json').write_text(json.dumps(result, indent=2))
    return result


def make_demonstrations(args, run: pathlib.Path, summary: dict) -> list[str]:
    """The expert's demonstration bag of this run (made once; a resumed run reuses it)."""
    if args.demonstrations <= 0:
        return []
    bag = run / 'demonstrations'
    if bag.exists() and any(bag.iterdir()):
        print(f'demo: reusing the demonstrations in {bag}', flush=True)
        return [str(bag)]
    from rl_nav_tools.learning.demonstrations import Summary, expert_transitions, write_bag
    t0, made = time.monotonic(), Summary()
    obs_cfg, task_cfg = agent_configs(args.agent_overrides)
    write_bag(bag, expert_transitions(args.demonstrations, 1000 + args.seed, args.demo_noise,
                                      args.world, obs_cfg, made, task_cfg,
                                      workers=args.demo_workers),
              layout=obs_cfg.layout, reward_layout=task_cfg.reward_layout)
    summary['demonstrations'] = {'episodes': made.episodes, 'transitions': made.transitions,
                                 'expert_success': round(made.success, 3),
                                 'seconds': round(time.monotonic() - t0, 1)}
    print(f'demo: {made.episodes} expert demonstrations ({made.transitions} transitions, '
          f'expert success {made.success:.0%}) in {time.monotonic() - t0:.0f} s -> {bag}',
          flush=True)
    return [str(bag)]


def validated(gate: ValidationGate, monitor: Monitor) -> bool:
    """The gate's check of the trainer's latest weights (True without validation)."""
    if not gate.enabled:
        return True
    if monitor.weights is None:
        return False
    from rl_nav_agent.core.weights import WeightsError
    from rl_nav_agent.nodes.messages import msg_to_bundle
    t0 = time.monotonic()
    try:
        passed = gate.check(msg_to_bundle(monitor.weights), monitor.trained_episodes)
    except WeightsError as e:       # the trainer's own weights: not expected
        print(f'demo: validation skipped, the latest weights are refused: {e}', flush=True)
        return False
    c = gate.checks[-1]
    print(f"demo: validation of policy v{c['policy_version']} on {len(gate.seeds)} seeds: "
          f"success {c['success']:.0%}, collision {c['collision']:.0%} in "
          f"{time.monotonic() - t0:.1f} s: " + (
              'stopping' if passed else f'below the target, training on (next check after '
              f'{gate.wait} more episodes)'), flush=True)
    return passed


def train(launcher, monitor, args, run: pathlib.Path, summary: dict):
    """Trainer and agent against the running simulator until the success target or the
    budget (which includes making the demonstrations); the trainer writes checkpoint.pt as
    it stops."""
    start = time.monotonic()
    demos = make_demonstrations(args, run, summary)
    hidden = '[' + args.hidden + ']'
    launcher.start('trainer', 'rl_nav_agent', 'trainer_node', ros_args=[
        '-p', f'run_dir:={run}', '-p', f'seed:={args.seed}', '-p', f'hidden:={hidden}',
        '-p', f'learning_starts:={args.learning_starts}', '-p', 'use_sim_time:=true',
        '-p', 'demonstration_bags:=' + (f"[{','.join(demos)}]" if demos else "['']"),
        *ros_params(args.trainer_overrides)])
    # The agent starts once the trainer listens: a transitions topic is volatile, so what
    # an agent publishes before the trainer's reader exists never reaches it.
    if not monitor.wait_for_subscriber('transitions', 1, timeout=args.trainer_start_timeout):
        raise RuntimeError(f'the trainer did not subscribe to transitions within '
                           f'{args.trainer_start_timeout:.0f} s; see {run}/logs/trainer.log')
    launcher.start('agent', 'rl_nav_agent', 'agent_node', ros_args=[
        '-p', f'seed:={args.seed}', '-p', 'use_sim_time:=true',
        *ros_params(args.agent_overrides)], nice=args.nice)
    last = (start, 0)
    reached = False
    rule = StopRule(args.target_success, args.target_collision, args.window,
                    args.hold_windows)
    gate = ValidationGate(args.target_success, args.target_collision, args.validate_episodes,
                          args.window if args.validate_wait is None else args.validate_wait,
                          *agent_configs(args.agent_overrides), world=args.world)
    thresholds = {}         # rolling training success mark -> wall s since the start
    while time.monotonic() - start < args.budget:
        monitor.spin_for(args.progress_every)
        for name in ('sim', 'trainer', 'agent'):
            if not launcher.running(name):
                raise RuntimeError(f'{name} exited early; see {run}/logs/{name}.log')
        s = monitor.stats
        steps = s.env_steps if s else 0
        now = time.monotonic()
        rate = (steps - last[1]) / max(now - last[0], 1e-9)
        last = (now, steps)
        success = monitor.rate(EpisodeResult.OUTCOME_GOAL_REACHED)
        print(f'[{now - start:6.0f} s] steps {steps:7d} ({rate:5.0f}/s)  episodes '
              f'{monitor.episodes:5d}  success {success:6.1%}  collision '
              f'{monitor.rate(EpisodeResult.OUTCOME_COLLISION):6.1%}  policy v'
              f'{s.policy_version if s else 0}  updates {s.gradient_steps if s else 0} '
              f'({s.updates_per_second if s else 0:.0f}/s)', flush=True)
        if len(monitor.results) >= args.window:
            for mark in THRESHOLDS:
                if success >= mark and mark not in thresholds:
                    thresholds[mark] = round(now - start, 1)
            if rule.update(monitor.trained_episodes, success,
                           monitor.rate(EpisodeResult.OUTCOME_COLLISION)) and \
                    gate.due(monitor.trained_episodes) and validated(gate, monitor):
                reached = True
                break
    summary.update({'train_wall_s': round(time.monotonic() - start, 1),
                    'target_reached': reached,
                    'rolling_success_reached_s': {f'{m:.0%}': thresholds.get(m)
                                                  for m in THRESHOLDS},
                    'train_episodes': monitor.episodes,
                    'train_episodes_of_trained_policies': monitor.trained_episodes,
                    'train_success_last_window': monitor.rate(
                        EpisodeResult.OUTCOME_GOAL_REACHED),
                    'env_steps': monitor.stats.env_steps if monitor.stats else 0,
                    'gradient_steps': monitor.stats.gradient_steps if monitor.stats else 0,
                    'validation': {'episodes': len(gate.seeds), 'checks': gate.checks}})
    launcher.stop('agent')
    launcher.stop('trainer')          # writes checkpoint.pt and learning_curve.png
    if not (run / 'checkpoint.pt').exists():
        raise RuntimeError(f'the trainer wrote no {run}/checkpoint.pt ({summary["env_steps"]} '
                           f'transitions, {summary["gradient_steps"]} updates); see '
                           f'{run}/logs/trainer.log')
    from rl_nav_agent.training.checkpoint import load_checkpoint
    state = load_checkpoint(run / 'checkpoint.pt')
    summary['env_steps'] = int(state['env_steps'])    # the evaluated policy's own count
    summary['observation'] = observation_record(
        agent_configs(args.agent_overrides)[0], str(state.get('observation_layout', '')))
    print(f"demo: training stopped after {summary['train_wall_s']:.0f} s "
          f"({'target reached' if reached else 'time budget'}); evaluating on "
          f'{args.eval_episodes} held-out seeds', flush=True)


def main(argv=None):
    args = parse(sys.argv[1:] if argv is None else argv)
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = os.environ.get(
        'ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    os.environ.setdefault('ROS_DOMAIN_ID', str(random.SystemRandom().randint(1, 100)))
    run = pathlib.Path(args.runs) / args.name
    run.mkdir(parents=True, exist_ok=True)
    if args.fresh:          # a fresh run also makes its own demonstrations, on its clock
        import shutil
        for name in ('checkpoint.pt', 'metrics.csv'):
            (run / name).unlink(missing_ok=True)
        shutil.rmtree(run / 'demonstrations', ignore_errors=True)
    launcher = Launcher(run / 'logs')
    launcher.forward_signals()
    monitor = Monitor(args.window)
    summary = {}
    if args.eval_only and (run / 'summary.json').exists():   # keep the training figures
        summary = json.loads((run / 'summary.json').read_text())
        for key in ('eval', 'cross_eval', 'unseen_worlds', 'examples',
                    'eval_agent_params'):                                # redone now
            summary.pop(key, None)
        try:
            args.agent_overrides = trained_overrides(args, summary)
            args.eval_agent_overrides = with_plans(args, eval_overrides(
                args.agent_overrides, agent_overrides(args.eval_agent_param)))
        except ValueError as exc:
            raise SystemExit(f'demo: {run}: {exc}') from None
    args.world = trained_world(args, summary)   # --eval-only: the run's, unless --world
    summary.update({'world': args.world, 'algorithm': 'sac', 'eval_simulator': args.sim,
                    'ros_domain_id': int(os.environ['ROS_DOMAIN_ID'])})
    summary['demo_args' if not args.eval_only else 'eval_args'] = vars(args)
    if not args.eval_only:
        summary.update({'simulator': args.sim, 'seed': args.seed, 'budget_s': args.budget,
                        'target_success': args.target_success,
                        'target_collision': args.target_collision,
                        'hold_windows': args.hold_windows,
                        'validate_episodes': args.validate_episodes,
                        'training_sim_params': args.sim_overrides})
        from rl_nav_sim.perturbation import PerturbationConfig
        perturbation = PerturbationConfig.from_values(args.sim_overrides).active()
        if perturbation:
            summary['training_perturbation'] = perturbation
    print(f'demo: run folder {run}, ROS_DOMAIN_ID {os.environ["ROS_DOMAIN_ID"]}, ' + (
        'evaluation only' if args.eval_only else
        f'budget {args.budget:.0f} s, target {args.target_success:.0%} success and '
        f'<= {args.target_collision:.0%} collision in {args.hold_windows} disjoint windows of '
        f'{args.window} episodes'),
        flush=True)
    extra = {k: v for k, v in args.eval_agent_overrides.items()
             if args.agent_overrides.get(k, None) != v}
    if extra:
        print('demo: the evaluations add the agent parameters ' + ', '.join(
            f'{k}:={v}' for k, v in extra.items()) + ' (--eval-agent-param)', flush=True)
    code = 1
    try:
        training = not args.eval_only
        start_sim(launcher, args.sim, args, args.sim_overrides if training else None)
        if args.eval_only:
            if not (run / 'checkpoint.pt').exists():
                raise SystemExit(f'demo --eval-only: no {run}/checkpoint.pt to evaluate')
            print(f'demo: evaluating {run}/checkpoint.pt on {args.eval_episodes} held-out '
                  'seeds (no training)', flush=True)
        else:
            train(launcher, monitor, args, run, summary)
            if args.sim_overrides:      # evaluated in a clean simulator
                start_sim(launcher, args.sim, args)
        if args.eval_plan != 'none':
            start_planner(launcher, args, run)
        bag = run / 'eval_bag'
        if bag.exists():
            import shutil
            shutil.rmtree(bag)
        launcher.start('recorder', 'rl_nav_tools', 'recorder_node', ros_args=[
            '-p', f'output:={bag}', '-p', 'use_sim_time:=true'])
        monitor.wait_for_subscriber('/odom', 1, timeout=20.0)   # the recorder (agent stopped)
        result, agent = run_evaluation(run / 'checkpoint.pt', args.eval_episodes,
                                       timeout=max(300.0, args.eval_episodes * 10.0),
                                       overrides=args.eval_agent_overrides, args=[])
        launcher.stop('recorder')
        (run / 'eval.json').write_text(json.dumps(result, indent=2))
        render_first(agent, args.world, run / 'trajectory.png')
        summary['eval'] = {k: v for k, v in result.items() if k not in ('seeds', 'outcomes')}
        # the agent parameters the evaluating node ran with, as it read them
        summary['eval_agent_params'] = {k: agent.p[k] for k in args.eval_agent_overrides}
        summary['examples'] = render_examples(agent, args.world, run / 'trajectories')
        print(table(result) if result.get('episodes') else 'no evaluation episode finished')
        code = 0 if result.get('episodes') == args.eval_episodes else 1
        if args.cross_eval == 'other':
            other = next(name for name in SIMULATORS if name != args.sim)
            cross = cross_evaluate(launcher, other, args, run)
            summary['cross_eval'] = {'simulator': other, **{
                k: v for k, v in cross.items() if k not in ('seeds', 'outcomes')}}
            print(f'demo: the same policy, unchanged, in {other}:')
            print(table(cross) if cross.get('episodes') else 'no evaluation episode finished')
            if cross.get('episodes') != args.eval_episodes:
                code = 1
        evaluate_unseen(run, args, summary)
    except KeyboardInterrupt:
        print('demo: interrupted, stopping', flush=True)
        code = 130
    finally:
        launcher.stop_all()
        monitor.close()
        (run / 'summary.json').write_text(json.dumps(summary, indent=2))
    log_evaluations(run, summary)
    mark_evaluations(run, summary)
    from rl_nav_tools.run.report import write_report
    print(f'demo: results in {run}/ (open {write_report(run)})', flush=True)
    return code


def evaluate_unseen(run: pathlib.Path, args, summary: dict):
    """The same policy on the world families it did not train in (all of them after
    training on the mix; simulator core, the first --unseen-episodes held-out seeds of
    each; with --eval-plan, steered along plans made on the robot's own scans or the map,
    as agent_node is by planner_node): unseen_worlds.json and the summary."""
    if args.unseen_episodes <= 0:
        return
    from rl_nav_tools.learning.core_training import evaluate
    from rl_nav_tools.run.evaluate import policy_from_checkpoint
    from rl_nav_tools.run.rendering import render_record
    obs_cfg, task_cfg = agent_configs(args.eval_agent_overrides)
    policy = policy_from_checkpoint(run / 'checkpoint.pt', obs_cfg.dim)
    plan = unseen_plan(args)
    along = (f", along plans on {'its own scans' if args.eval_plan == 'scans' else 'the map'}"
             if plan else '')
    results = {}
    for world in (w for w in FAMILIES if w != args.world):
        r = evaluate(policy, args.unseen_episodes, obs_cfg, world, task_cfg,
                     keep_failure=True, **plan)
        results[world] = {'episodes': args.unseen_episodes, 'success_rate': r['success'],
                          'collision_rate': r['collision'],
                          'timeout_rate': round(max(1.0 - r['success'] - r['collision'],
                                                    0.0), 6),     # never -0.0
                          'collision_kinds': r['collision_kinds'],
                          'commands_changed': r['commands_changed'],
                          'plan': args.eval_plan, 'plan_lookahead': plan.get(
                              'plan_lookahead', 0.0), 'plan_steered': r['plan_steered'],
                          'failure': None}
        failed = r['first_failure']
        if failed is not None and failed['poses']:     # a picture of the first failure
            name = f"unseen_{world}_{failed['outcome']}_{failed['seed']}.png"
            render_record(world, failed['seed'], failed['poses'], failed['goal'],
                          run / 'trajectories' / name)
            results[world]['failure'] = {'seed': failed['seed'],
                                         'outcome': failed['outcome'], 'file': name}
        print(f"demo: unseen world {world}: {r['success']:.0%} success, "
              f"{r['collision']:.0%} collision ({args.unseen_episodes} episodes, core{along})",
              flush=True)
    (run / 'unseen_worlds.json').write_text(json.dumps(results, indent=2))
    summary['unseen_worlds'] = results


def evaluations_of(summary: dict) -> list[tuple[str, dict]]:
    """(simulator, result) of each held-out evaluation in the summary that finished."""
    pairs = [(summary.get('eval_simulator'), summary.get('eval')),
             ((summary.get('cross_eval') or {}).get('simulator'), summary.get('cross_eval'))]
    return [(sim, result) for sim, result in pairs if sim and result and result.get('episodes')]


def mark_evaluations(run: pathlib.Path, summary: dict):
    """Redraw learning_curve.png with the held-out evaluations marked at the final step."""
    from rl_nav_agent.training.metrics import plot_learning_curve
    marks = [(summary.get('env_steps', 0), result['success_rate'], result['collision_rate'],
              simulator) for simulator, result in evaluations_of(summary)]
    if (run / 'metrics.csv').exists():
        try:
            plot_learning_curve(run / 'metrics.csv', run / 'learning_curve.png', marks)
        except Exception as exc:      # a picture must never fail the run
            print(f'demo: learning curve not redrawn: {exc}', flush=True)


def log_evaluations(run: pathlib.Path, summary: dict):
    """The held-out evaluations as TensorBoard points (eval/<simulator>/...) at the
    run's final environment step, beside the trainer's curves."""
    evaluations = evaluations_of(summary)
    if not evaluations:
        return
    try:
        from rl_nav_agent.training.tensorboard_log import TensorBoardLog
        log = TensorBoardLog(run / 'tensorboard', '.eval')
    except ImportError as exc:
        print(f'demo: evaluations not logged to TensorBoard ({exc})', flush=True)
        return
    for simulator, result in evaluations:
        log.write_eval(result, simulator, int(summary.get('env_steps', 0)))
    log.close()


if __name__ == '__main__':
    sys.exit(main())
