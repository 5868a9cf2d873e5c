"""multihost: one learner host and N actor hosts over DDS, on one machine (network namespaces).

    cluster = Cluster(pathlib.Path('runs/scale'), actors=2)
    cluster.start()                    # namespaces, trainer + probe, sim + agent + probe per actor
    cluster.records('learner', 'training_stats')    # what the learner host's probe saw
    cluster.net.link('actor1', up=False)            # a fault
    cluster.stop()                     # processes, then the namespaces

Each host is a network namespace with its own hostname (netns.Topology); the processes are
the real executables, with ordinary ROS 2 discovery between them: one ROS_DOMAIN_ID,
ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET, and Fast DDS's UDPv4 transport only (on one machine
its shared-memory transport would carry the data past the namespaces' links; between real
machines it cannot). Every actor host runs its own simulator and owns its own clock: its
nodes live in the namespace /<host>, /clock and /tf are remapped there, and only the
learning topics (transition_batches, episode_results, policy_weights, training_stats) are
shared by all. The learner needs no clock (the trainer runs on wall time).

`multihost --actors 1,2,3` (make bench-scale) measures throughput, weights latency and
bytes per link for 1..N actor hosts; tests/test_multihost.py runs the faults.
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import random
import statistics
import sys
import time

from rl_nav_harness.actor_host import start_actor
from rl_nav_tools.run.launcher import Launcher
from rl_nav_harness.netns import Topology, unavailable


def host_env(domain: int, static_peers=()) -> dict:
    """A host's DDS settings: SUBNET discovery (multicast on the bridge), or with
    static_peers no automatic discovery beyond the host itself and those addresses
    contacted directly (ROS_STATIC_PEERS, for networks that pass no multicast)."""
    env = {'ROS_DOMAIN_ID': str(domain), 'ROS_AUTOMATIC_DISCOVERY_RANGE': 'SUBNET',
           'FASTDDS_BUILTIN_TRANSPORTS': 'UDPv4', 'ROS_STATIC_PEERS': ''}
    if static_peers:
        env.update(ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
                   ROS_STATIC_PEERS=';'.join(static_peers))
    return env


class Cluster:
    def __init__(self, out: pathlib.Path, actors: int, domain: int | None = None,
                 tag: str | None = None, trainer_params=(), agent_params=(), sim_params=(),
                 net: int = 231):
        self.out = pathlib.Path(out)
        self.out.mkdir(parents=True, exist_ok=True)
        self.domain = domain if domain is not None else random.SystemRandom().randint(101, 200)
        self.tag = tag or f'rln{os.getpid() % 100000}'
        self.actors = [f'actor{k + 1}' for k in range(actors)]
        self.spare = []                    # actor hosts made now, started later (late joiners)
        self.trainer_params, self.agent_params = list(trainer_params), list(agent_params)
        self.sim_params = list(sim_params)
        self.net_id = net
        self.net = None
        self.launcher = Launcher(self.out / 'logs')

    def start(self, late_joiners: int = 0, trainer: bool = True):
        """The namespaces (with `late_joiners` more actor hosts, not started), then the
        learner host's trainer and probe and each actor host's simulator, agent and probe."""
        self.spare = [f'actor{len(self.actors) + k + 1}' for k in range(late_joiners)]
        self.net = Topology(self.tag, ['learner', *self.actors, *self.spare], self.net_id)
        self.net.create()
        self.probe('learner')
        if trainer:
            self.start_trainer()
        for k, host in enumerate(self.actors):
            self.start_actor(host, seed=k)

    def start_trainer(self, name: str = 'trainer', params=None):
        """A trainer on the learner host: with the cluster's trainer_params, or only with
        `params` when given (a second, different trainer)."""
        self.launcher.start(name, 'rl_nav_agent', 'trainer_node', ros_args=[
            '-p', f'run_dir:={self.out / name}', '-p', 'tensorboard:=false',
            *(self.trainer_params if params is None else params)],
            prefix=self.net.prefix('learner'), env=host_env(self.domain))

    def start_actor(self, host: str, seed: int = 0, agent_params=(), static: bool = False):
        """static: this host finds the learner through ROS_STATIC_PEERS (its address)
        instead of SUBNET discovery."""
        peers = [self.net.address['learner']] if static else ()
        env, prefix = host_env(self.domain, peers), self.net.prefix(host)
        self.probe(host, peers)
        start_actor(self.launcher, host, 'sim_node', seed, self.sim_params,
                    [*self.agent_params, *agent_params], names=(f'{host}_sim', f'{host}_agent'),
                    prefix=prefix, env=env, nice=5)

    def probe(self, host: str, static_peers=()):
        path = self.out / f'probe_{host}.jsonl'
        path.unlink(missing_ok=True)
        clock = ['-p', f'clock_topic:=/{host}/clock'] if host != 'learner' else []
        self.launcher.start(f'{host}_probe', 'rl_nav_harness', 'topic_probe', ros_args=[
            '-p', f'out:={path}', *clock], prefix=self.net.prefix(host),
            env=host_env(self.domain, static_peers))

    def records(self, host: str, topic: str | None = None) -> list[dict]:
        path = self.out / f'probe_{host}.jsonl'
        if not path.exists():
            return []
        rows = []
        for line in path.read_text().splitlines():
            try:
                row = json.loads(line)
            except json.JSONDecodeError:        # a line being written
                continue
            if topic is None or row['topic'] == topic:
                rows.append(row)
        return rows

    def last_stats(self) -> dict | None:
        rows = self.records('learner', 'training_stats')
        return rows[-1] if rows else None

    def per_publisher(self, stats: dict | None = None) -> dict:
        """{actor host: (transitions, lost)} from the trainer's last statistics."""
        stats = stats or self.last_stats() or {}
        out = {}
        for who, n, lost in zip(stats.get('publishers', []),
                                stats.get('publisher_transitions', []),
                                stats.get('publisher_lost', [])):
            host = who.split('/', 1)[0]          # '<hostname>/<node>'
            got = out.get(host, (0, 0))
            out[host] = (got[0] + n, got[1] + lost)
        return out

    def log(self, name: str) -> str:
        path = self.out / 'logs' / f'{name}.log'
        return path.read_text(errors='replace') if path.exists() else ''

    def stop(self) -> dict:
        try:
            return self.launcher.stop_all(together=True)     # hosts stop independently
        finally:
            if self.net is not None:
                self.net.destroy()


def wait_until(predicate, timeout: float, what: str, poll: float = 0.5):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(poll)
    raise TimeoutError(f'not within {timeout:.0f} s: {what}')


# ---- make bench-scale ------------------------------------------------------------------
MODES = {
    # the learner is the bottleneck: make demo's network and update-to-data ratio
    'learner-bound': ['-p', 'hidden:=[128, 128]', '-p', 'updates_per_step:=0.5'],
    # it is not: a small network and few updates per step
    'actor-bound': ['-p', 'hidden:=[32, 32]', '-p', 'batch_size:=64',
                    '-p', 'updates_per_step:=0.1'],
}


def measure(out: pathlib.Path, actors: int, mode: str, seconds: float,
            warmup: float, max_intake_lag: float = 5.0) -> dict:
    """One configuration: start, let it settle for `warmup` s, measure for `seconds` s."""
    cluster = Cluster(out / f'{mode}_{actors}', actors, trainer_params=[
        '-p', 'learning_starts:=1000', '-p', f'max_intake_lag:={max_intake_lag}',
        *MODES[mode]])
    try:
        cluster.start()
        wait_until(lambda: len(cluster.per_publisher()) == actors, 60.0,
                   'every actor host counted by the trainer')
        time.sleep(warmup)
        before, links0, t0 = cluster.last_stats(), {
            h: cluster.net.counters(h) for h in ['learner', *cluster.actors]}, time.time()
        time.sleep(seconds)
        after, links1, t1 = cluster.last_stats(), {
            h: cluster.net.counters(h) for h in ['learner', *cluster.actors]}, time.time()
        span = max(after['wall'] - before['wall'], 1e-9)
        per0, per1 = cluster.per_publisher(before), cluster.per_publisher(after)
        latency = {}
        for host in cluster.actors:
            lat = [r['latency_s'] for r in cluster.records(host, 'policy_weights')
                   if r['latency_s'] is not None and t0 <= r['wall'] <= t1]
            latency[host] = ({'median_ms': round(1000 * statistics.median(lat), 1),
                              'max_ms': round(1000 * max(lat), 1), 'versions': len(lat)}
                             if lat else None)
        return {
            'mode': mode, 'actor_hosts': actors, 'seconds': round(span, 1),
            'transitions_per_s': round((after['env_steps'] - before['env_steps']) / span, 1),
            'per_host_transitions_per_s': {
                h: round((per1.get(h, (0, 0))[0] - per0.get(h, (0, 0))[0]) / span, 1)
                for h in cluster.actors},
            'updates_per_s': round((after['gradient_steps'] - before['gradient_steps'])
                                   / span, 1),
            'lost': after['lost'] - before['lost'],
            'training_success_rate': after['success_rate'],
            'weights_latency': latency,
            'link_bytes_per_s': {h: {k: round((links1[h][k] - links0[h][k]) / (t1 - t0))
                                     for k in ('rx_bytes', 'tx_bytes')} for h in links1},
        }
    finally:
        cluster.stop()


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--actors', default='1,2,3', help='actor host counts to measure')
    ap.add_argument('--modes', default=','.join(MODES), help=', '.join(MODES))
    ap.add_argument('--seconds', type=float, default=60.0, help='measured seconds each')
    ap.add_argument('--warmup', type=float, default=20.0, help='seconds before measuring')
    ap.add_argument('--max-intake-lag', type=float, default=5.0,
                    help="the trainer's max_intake_lag, s (its default)")
    ap.add_argument('--out', default='runs/scale')
    args = ap.parse_args(sys.argv[1:] if argv is None else argv)
    why = unavailable()
    if why:
        print(f'multihost: {why}', file=sys.stderr)
        return 2
    out = pathlib.Path(args.out)
    rows = []
    for mode in args.modes.split(','):
        for n in (int(a) for a in args.actors.split(',')):
            row = measure(out, n, mode, args.seconds, args.warmup, args.max_intake_lag)
            rows.append(row)
            print(json.dumps(row), flush=True)
    (out / 'scale.json').write_text(json.dumps(rows, indent=2))
    return 0


if __name__ == '__main__':
    sys.exit(main())
