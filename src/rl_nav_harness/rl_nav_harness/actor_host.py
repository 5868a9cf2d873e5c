"""actor_host: one actor host of a multi-machine run, its simulator and its agent.

    ros2 run rl_nav_harness actor_host                      # namespace /<this hostname>
    ros2 run rl_nav_harness actor_host --name cell_3 --sim kinematic_sim --seed 3 \\
        --agent-param shield_radius:=0.2 --sim-param world:=warehouse

Starts the simulator and agent_node (as `ros2 run` would) in the namespace /<name>, with
that host's /clock and /tf remapped into it, so that every actor host owns its clock and
frames, while the learning topics (transition_batches, transitions, episode_results,
policy_weights, training_stats) stay global and reach the one trainer on the ROS domain.
Exits when either process exits (with its code), so a supervisor (systemd, a container's
restart policy) restarts the host as a whole. docs/MULTIHOST.md describes the deployment.
"""

from __future__ import annotations

import argparse
import re
import socket
import sys

from rl_nav_tools.run.launcher import Launcher

SHARED = ('transition_batches', 'transitions', 'episode_results', 'policy_weights',
          'training_stats')


def host_name(raw: str) -> str:
    """A hostname as a ROS namespace token (letters, digits, '_'; not starting with a digit)."""
    name = re.sub(r'[^A-Za-z0-9_]', '_', raw) or 'actor'
    return name if not name[0].isdigit() else f'host_{name}'


def actor_remaps(host: str) -> list[str]:
    """A host's nodes in /<host>, its clock and tf there, the learning topics shared."""
    out = ['-r', f'__ns:=/{host}']
    for name in ('/clock', '/tf', '/tf_static'):
        out += ['-r', f'{name}:=/{host}{name}']
    for topic in SHARED:
        out += ['-r', f'{topic}:=/{topic}']
    return out


def params(items) -> list[str]:
    out = []
    for item in items:
        if ':=' not in item:
            raise SystemExit(f'actor_host: {item!r} is not NAME:=VALUE')
        out += ['-p', item]
    return out


def start_actor(launcher: Launcher, host: str, sim: str = 'sim_node', seed: int = 0,
                sim_args=(), agent_args=(), names=('sim', 'agent'), **start):
    """Start actor host `host`'s simulator and agent_node with `launcher` (under `names`),
    remapped by actor_remaps; sim_args and agent_args are more ROS arguments ('-p', ...);
    `start` goes to Launcher.start (prefix, env, nice)."""
    remaps = actor_remaps(host)
    launcher.start(names[0], 'rl_nav_sim', sim, ros_args=[
        *remaps, '-p', f'seed:={seed}', *sim_args], **start)
    launcher.start(names[1], 'rl_nav_agent', 'agent_node', ros_args=[
        *remaps, '-p', f'seed:={seed}', '-p', 'use_sim_time:=true', *agent_args], **start)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--name', default='', help="namespace of this host ('' = its hostname)")
    ap.add_argument('--sim', default='sim_node', choices=('sim_node', 'kinematic_sim'))
    ap.add_argument('--seed', type=int, default=0, help='simulator and agent seed')
    ap.add_argument('--agent-param', action='append', default=[], metavar='NAME:=VALUE')
    ap.add_argument('--sim-param', action='append', default=[], metavar='NAME:=VALUE')
    ap.add_argument('--logs', default='', help="folder of the two logs ('' = ./actor_logs)")
    args = ap.parse_args(sys.argv[1:] if argv is None else argv)
    host = host_name(args.name or socket.gethostname())
    launcher = Launcher(args.logs or 'actor_logs')
    launcher.forward_signals()
    print(f'actor_host /{host}: {args.sim} and agent_node, logs in {launcher.log_dir}',
          flush=True)
    try:
        start_actor(launcher, host, args.sim, args.seed, params(args.sim_param),
                    params(args.agent_param))
        gone = launcher.wait_any_exit(['sim', 'agent'], timeout=float('inf'))
        code = launcher.procs[gone].returncode if gone else 0
        print(f'actor_host /{host}: {gone} exited with {code}', flush=True)
        return code
    except KeyboardInterrupt:
        return 0
    finally:
        launcher.stop_all()


if __name__ == '__main__':
    sys.exit(main())
