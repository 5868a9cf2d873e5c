"""evaluate: N episodes on held-out seeds with the deterministic policy of a checkpoint.

    evaluate --checkpoint runs/demo/checkpoint.pt --episodes 50 --out runs/demo/eval.json \
        [--render runs/demo/trajectory.png --world random_obstacles] [--ros-args ...]
    evaluate --checkpoint policies/sac_random_obstacles.npz     # a policy file works too

Needs a running simulator (sim_node) on the same ROS domain. Reports success, collision and
timeout rates, mean steps and path length, SPL (success weighted by path length, with
the straight start-goal distance standing in for the shortest path) and plan_steered (the
share of steps steered along a plan, with a planner beside it) as JSON and a table.
With a reset service at most the 100 held-out seeds are run; with `-p use_reset:=false`
(a simulator or robot without one) no seed is used and --episodes has no such limit.
Ctrl-C (SIGINT) stops it with the summary of the episodes finished so far (exit 130).
"""

from __future__ import annotations

import argparse
import json
import pathlib
import sys
import time

import numpy as np
import rclpy
from rclpy.utilities import remove_ros_args

from rl_nav_common.episodes import EVAL_EPISODES, eval_seeds
from rl_nav_common.node_main import init, requested
from rl_nav_msgs.msg import EpisodeResult
from rl_nav_agent.core import outcomes
from rl_nav_agent.core.policy import Policy
from rl_nav_agent.core.policy_file import load_policy
from rl_nav_agent.core.weights import WeightsError
from rl_nav_agent.nodes.agent_node import AgentNode
from rl_nav_agent.training.checkpoint import CheckpointError, load_checkpoint
from rl_nav_agent.training.learner import LearnerBase
from rl_nav_tools.run.rendering import render_record


def summarize(results) -> dict:
    n = len(results)
    if n == 0:
        return {'episodes': 0}
    outcome = [r.outcome for r in results]
    success = np.array([o == EpisodeResult.OUTCOME_GOAL_REACHED for o in outcome], float)
    shortest = np.array([r.start_goal_distance for r in results], float)
    path = np.array([r.path_length for r in results], float)
    spl = success * shortest / np.maximum(np.maximum(path, shortest), 1e-9)
    return {
        'episodes': n,
        'success_rate': float(success.mean()),
        'collision_rate': outcome.count(EpisodeResult.OUTCOME_COLLISION) / n,
        'timeout_rate': outcome.count(EpisodeResult.OUTCOME_TIMEOUT) / n,
        'aborted_rate': outcome.count(EpisodeResult.OUTCOME_ABORTED) / n,
        'mean_steps': float(np.mean([r.steps for r in results])),
        'mean_path_length_m': float(path.mean()),
        'mean_return': float(np.mean([r.episode_return for r in results])),
        'spl': float(spl.mean()),
        'seeds': [int(r.world_seed) for r in results],
        'outcomes': [outcomes.name(o) for o in outcome],
    }


def table(summary: dict) -> str:
    rows = [('episodes', f"{summary['episodes']}"),
            ('success', f"{summary['success_rate']:.1%}"),
            ('collision', f"{summary['collision_rate']:.1%}"),
            ('timeout', f"{summary['timeout_rate']:.1%}"),
            ('mean steps', f"{summary['mean_steps']:.1f}"),
            ('mean path length', f"{summary['mean_path_length_m']:.2f} m"),
            ('SPL', f"{summary['spl']:.3f}")]
    width = max(len(k) for k, _ in rows)
    return '\n'.join(f'{k:<{width}}  {v}' for k, v in rows)


def policy_from_checkpoint(path, obs_dim: int) -> Policy:
    """The published policy of a trainer checkpoint (.pt) or a policy file (.npz)."""
    if str(path).endswith('.npz'):
        bundle = load_policy(path)[0]
    else:
        bundle = LearnerBase.policy_from_state(load_checkpoint(path))
    policy = Policy(obs_dim, 2, backend='numpy')       # as agent_node acts
    policy.load(bundle)
    return policy


def run_evaluation(checkpoint, episodes: int, timeout: float, overrides=None,
                   args=None, handle_signals: bool = False) -> tuple[dict, AgentNode]:
    """Evaluate in this process: an AgentNode in evaluate mode on held-out seeds.
    handle_signals: SIGINT/SIGTERM end the evaluation with the summary of the episodes so
    far ('interrupted': True), for the evaluate executable."""
    context = rclpy.Context()
    if handle_signals:
        # SIGINT and SIGTERM only set a flag (node_main.init): the loop ends between
        # callbacks with the context valid, and the episodes so far are summarised
        init(args, context)
    else:                               # the caller's (the demo's KeyboardInterrupt)
        rclpy.init(args=args, context=context)
    # the held-out seeds are given to the agent's resets; without resets it uses none
    seeds = eval_seeds(min(episodes, EVAL_EPISODES))
    params = {'mode': 'evaluate', 'episodes': episodes, 'episode_seeds': seeds}
    params.update(overrides or {})
    probe = AgentNode('evaluator', overrides=params, context=context)
    probe.keep_records = episodes          # every episode's path, for pictures
    obs_dim = probe.obs_cfg.dim
    try:
        if probe.p['use_reset'] and episodes > EVAL_EPISODES:
            raise ValueError(f'--episodes {episodes}: there are {EVAL_EPISODES} held-out '
                             'seeds for episodes started by a reset; with -p '
                             'use_reset:=false no seed is used and any number can run')
        probe.policy = policy_from_checkpoint(checkpoint, obs_dim)
        where = 'held-out seeds' if probe.p['use_reset'] else 'episodes without resets'
        probe.get_logger().info(f'evaluating policy v{probe.policy.version} '
                                f'({probe.policy.algorithm}) from {checkpoint} on '
                                f'{episodes} {where}')
        executor = rclpy.executors.SingleThreadedExecutor(context=context)
        executor.add_node(probe)
        deadline = time.monotonic() + timeout
        while not probe.finished() and time.monotonic() < deadline and context.ok() \
                and not (handle_signals and requested()):
            executor.spin_once(timeout_sec=0.2)
        executor.remove_node(probe)
        summary = summarize(probe.results)
        if summary['episodes']:        # the share of steps a plan steered (plan_lookahead)
            summary['plan_steered'] = round(sum(r.steered for r in probe.robots) / max(
                sum(r.observed for r in probe.robots), 1), 4)
        if handle_signals and requested():
            summary['interrupted'] = True
        return summary, probe
    finally:
        probe.destroy_node()
        rclpy.try_shutdown(context=context)


def render_first(agent: AgentNode, world: str, path) -> pathlib.Path | None:
    if not agent.trajectories:
        return None
    record = agent.trajectories[0]
    return render_record(world, record.seed, record.poses, record.goal, path)


def render_examples(agent: AgentNode, world: str, folder, per_outcome: int = 3) -> list[dict]:
    """Pictures of the first `per_outcome` episodes of each outcome (successes and each kind
    of failure) in folder/<outcome>_<seed>.png; [{'outcome', 'seed', 'file'}]."""
    folder = pathlib.Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    shown, counts = [], {}
    for record in agent.trajectories:
        name = outcomes.name(record.outcome)
        if counts.get(name, 0) >= per_outcome or len(record.poses) < 1:
            continue
        counts[name] = counts.get(name, 0) + 1
        path = folder / f'{name}_{record.seed}.png'
        render_record(world, record.seed, record.poses, record.goal, path)
        shown.append({'outcome': name, 'seed': int(record.seed), 'file': path.name})
    return shown


def main(argv=None):
    argv = sys.argv if argv is None else argv
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--checkpoint', required=True)
    ap.add_argument('--episodes', type=int, default=50)
    ap.add_argument('--timeout', type=float, default=600.0, help='wall seconds at most')
    ap.add_argument('--out', help='write the JSON summary here')
    ap.add_argument('--render', help='PNG of the first episode')
    ap.add_argument('--world', default='random_obstacles', help='world of the simulator, '
                    'for --render')
    args = ap.parse_args(remove_ros_args(argv)[1:])
    try:
        summary, agent = run_evaluation(args.checkpoint, args.episodes, args.timeout,
                                        args=argv, handle_signals=True)
    except (CheckpointError, WeightsError, FileNotFoundError, ValueError) as exc:
        print(f'evaluate: {exc}', file=sys.stderr)
        return 2
    if summary.get('interrupted'):
        print(f"evaluate: interrupted after {summary['episodes']} of {args.episodes} "
              'episodes; the summary is of those', file=sys.stderr)
    elif summary['episodes'] < args.episodes:
        print(f"evaluate: only {summary['episodes']} of {args.episodes} episodes finished "
              f'within {args.timeout:.0f} s', file=sys.stderr)
    if args.out:
        pathlib.Path(args.out).write_text(json.dumps(summary, indent=2))
    if args.render:
        render_first(agent, args.world, args.render)
    print(table(summary) if summary['episodes'] else 'no episode finished', flush=True)
    if summary.get('interrupted'):
        return 130
    return 0 if summary['episodes'] == args.episodes else 1


if __name__ == '__main__':
    sys.exit(main())
