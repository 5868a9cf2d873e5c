"""soak (make soak, MINUTES=60): simulator, agent, trainer and recorder train together for a
long time while every --sample seconds this program records, per process, RSS and CPU, and
the message rates, transitions sent (sequence numbers on transition_batches, gaps counted)
and received (the trainer's statistics), the replay buffer size, checkpoint writes and bag
splits.

    soak --minutes 60 --out runs/soak

At the end it stops every process, reads every bag split back, and writes
<out>/soak_report.json and <out>/rss.png. Pass criteria (printed, and the exit code):

  - RSS growth after the warm-up (the first --warmup-minutes, default a fifth of the run
    up to 10 min) under --max-rss-growth (10 %) for every process;
  - no transition lost between agent and trainer: no sequence gap seen here, none counted
    by the trainer, and, once the agent has stopped and the trainer's statistics have
    caught up (--drain-timeout), every transition seen here taken by the trainer (into its
    buffer, or dropped and counted);
  - no process exited or was restarted during the run, and each stopped cleanly;
  - every bag split readable (rosbags), with the message count of each.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import pathlib
import random
import shutil
import sys
import time

from rl_nav_tools.run.launcher import Launcher
from rl_nav_harness.run_watch import Watch, proc_stat, read_splits


def plot_rss(samples: list[dict], names, warmup_s: float, path: pathlib.Path):
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(8, 4.5))
    t = [s['t'] / 60.0 for s in samples]
    for name in names:
        ax.plot(t, [s['rss_mb'][name] for s in samples], label=name)
    ax.axvline(warmup_s / 60.0, color='grey', linestyle='--', label='end of warm-up')
    ax.set_xlabel('minutes')
    ax.set_ylabel('RSS, MB')
    ax.set_title('soak: resident memory per process')
    ax.grid(alpha=0.3)
    ax.legend(loc='center right', fontsize='small')
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def received(stats) -> int:
    """Transitions the trainer has taken: into its buffer, or dropped and counted."""
    return stats.env_steps + stats.transitions_dropped if stats is not None else 0


def before_match(monitor: Watch) -> int:
    """Transitions the agent numbered that the trainer could never take: those it published
    before its writer and the trainer's reader had matched (the topic is volatile; the
    agent holds what it sends only until some reader matches, and a recorder or this
    monitor may match first), which the trainer's sequence counts cannot see either. The
    smallest shortfall of the trainer's count against the agent's numbering over the
    trainer's reports since its first transition: a shortfall that never closes."""
    shortfalls = [numbered - got for numbered, (_, _, got, _)
                  in zip(monitor.numbered_at_stats, monitor.stats_log) if got > 0]
    return max(min(shortfalls), 0) if shortfalls else 0


def drain(monitor: Watch, timeout: float) -> dict:
    """Spin until the trainer's statistics account for every transition the agent
    numbered (the publishers have stopped) but those sent before it matched, or timeout
    seconds; what was counted then. Sent is the agent's numbering, not what this monitor
    saw: it may have matched the agent after the trainer did."""
    start = time.monotonic()
    while (received(monitor.stats) + before_match(monitor) < monitor.numbered
           and time.monotonic() - start < timeout):
        monitor.spin(0.2)
    return {'transitions_sent': monitor.numbered, 'transitions_seen_here': monitor.sent,
            'transitions_received': received(monitor.stats),
            'sent_before_the_trainer_matched': before_match(monitor),
            'sequence_gaps': monitor.gaps,
            'trainer_lost': monitor.stats.transitions_lost if monitor.stats else 0,
            'waited_s': round(time.monotonic() - start, 1)}


def run(args) -> dict:
    out = pathlib.Path(args.out)
    if out.exists():
        shutil.rmtree(out)
    out.mkdir(parents=True)
    duration = args.minutes * 60.0
    warmup = (args.warmup_minutes * 60.0 if args.warmup_minutes is not None
              else min(duration / 5.0, 600.0))
    launcher = Launcher(out / 'logs')
    monitor = Watch('soak_monitor')
    checkpoint = out / 'trainer' / 'checkpoint.pt'
    samples, events = [], []
    drained = {}
    try:
        launcher.start('sim', 'rl_nav_sim', 'sim_node', ros_args=[
            '-p', f'seed:={args.seed}', '-p', f'n_robots:={args.robots}'], nice=5)
        launcher.start('recorder', 'rl_nav_tools', 'recorder_node', ros_args=[
            '-p', f"output:={out / 'bag'}", '-p', f'split_max_bytes:={args.split_mb << 20}',
            '-p', 'use_sim_time:=true'])
        launcher.start('trainer', 'rl_nav_agent', 'trainer_node', ros_args=[
            '-p', f"run_dir:={out / 'trainer'}", '-p', f'seed:={args.seed}',
            '-p', 'hidden:=[128,128]', '-p', 'use_sim_time:=true',
            '-p', f'checkpoint_every:={args.checkpoint_every}'])
        # every transition the agent sends must reach the trainer: start it once the
        # trainer listens (the agent, without torch to import, is up first otherwise, and
        # would release what it holds to the recorder, which subscribes first)
        if not monitor.wait_for_trainer(120.0):
            raise RuntimeError(f"the trainer did not subscribe within 120 s; see {out / 'logs'}")
        robots = ("['" + "','".join(f'robot_{i}' for i in range(args.robots)) + "']"
                  if args.robots > 1 else "['']")
        # ...and hold what it sends until all three readers (this monitor, the recorder
        # and the trainer) have matched it: discovery may match the trainer last
        launcher.start('agent', 'rl_nav_agent', 'agent_node', ros_args=[
            '-p', f'seed:={args.seed}', '-p', 'use_sim_time:=true', '-p', f'robots:={robots}',
            '-p', 'transition_readers:=3'], nice=5)
        names = list(launcher.procs)
        pids = {n: p.pid for n, p in launcher.procs.items()}
        start = time.monotonic()
        last_cpu = {n: proc_stat(pid)[1] for n, pid in pids.items()}
        last = {'t': 0.0, 'clock': 0, 'episodes': 0, 'env_steps': 0}
        checkpoint_mtime, checkpoint_writes = None, 0
        while time.monotonic() - start < duration:
            try:
                monitor.spin(args.sample)
            except KeyboardInterrupt:
                events.append({'t': round(time.monotonic() - start, 1),
                               'interrupted': 'SIGINT'})
                print('soak: interrupted; stopping and reporting what was sampled', flush=True)
                break
            t = time.monotonic() - start
            stats = monitor.stats
            rss, cpu = {}, {}
            for n, pid in pids.items():
                r, c = proc_stat(pid)
                rss[n] = round(r, 1)
                cpu[n] = round(100.0 * (c - last_cpu[n]) / max(t - last['t'], 1e-9), 1)
                last_cpu[n] = c
            if checkpoint.exists() and checkpoint.stat().st_mtime != checkpoint_mtime:
                checkpoint_mtime = checkpoint.stat().st_mtime
                checkpoint_writes += 1
            env_steps = stats.env_steps if stats else 0
            dt = max(t - last['t'], 1e-9)
            sample = {
                't': round(t, 1), 'rss_mb': rss, 'cpu_percent': cpu,
                'sim_steps_per_s': round((monitor.clock_msgs - last['clock']) / dt, 1),
                'episodes_per_s': round((monitor.episodes - last['episodes']) / dt, 2),
                'env_steps_per_s': round((env_steps - last['env_steps']) / dt, 1),
                'transitions_sent': monitor.numbered, 'sequence_gaps': monitor.gaps,
                'transitions_received': received(stats),
                'trainer_lost': stats.transitions_lost if stats else 0,
                'buffer_size': stats.buffer_size if stats else 0,
                'gradient_steps': stats.gradient_steps if stats else 0,
                'success_rate': round(stats.success_rate, 3) if stats else 0.0,
                'checkpoint_writes': checkpoint_writes,
                'bag_splits': len(list((out / 'bag').glob('*'))) if (out / 'bag').exists()
                else 0}
            last = {'t': t, 'clock': monitor.clock_msgs, 'episodes': monitor.episodes,
                    'env_steps': env_steps}
            samples.append(sample)
            down = [n for n in names if not launcher.running(n)]
            if down:
                events.append({'t': round(t, 1), 'exited': down})
                break
            if args.progress:
                print(f"soak: [{t / 60:5.1f} min] rss {rss} cpu {cpu} steps/s "
                      f"{sample['env_steps_per_s']} sent {monitor.numbered} gaps {monitor.gaps} "
                      f"success {sample['success_rate']}", flush=True)
        # the agent stops first; then the trainer's statistics (every stats_period) are
        # waited for until they account for every transition seen on the topic, so that
        # 'received' is compared with 'sent' once nothing is in flight
        monitor.spin(0.5)
        codes = {'agent': launcher.stop('agent')}
        drained = drain(monitor, args.drain_timeout)
        for name in ('trainer', 'recorder', 'sim'):
            monitor.spin(0.5)
            codes[name] = launcher.stop(name)
    finally:
        launcher.stop_all()
        monitor.close()
    after = [s for s in samples if s['t'] >= warmup]
    growth = {}
    if after:
        for n in names:
            first, final = after[0]['rss_mb'][n], after[-1]['rss_mb'][n]
            growth[n] = round((final - first) / first, 4) if first else math.nan
    splits = read_splits(out / 'bag')
    final = samples[-1] if samples else {}
    criteria = {
        'rss_growth_after_warmup_below': bool(after) and all(
            g < args.max_rss_growth for g in growth.values()),
        'no_transition_lost': bool(drained) and drained['sequence_gaps'] == 0
        and drained['trainer_lost'] == 0
        and drained['transitions_received'] + drained['sent_before_the_trainer_matched']
        >= drained['transitions_sent'],
        'no_process_restarted': not events and all(c == 0 for c in codes.values()),
        'every_bag_split_readable': bool(splits) and all(s['readable'] for s in splits)}
    report = {'minutes': args.minutes, 'sample_s': args.sample, 'warmup_s': warmup,
              'ran_s': samples[-1]['t'] if samples else 0.0,
              'robots': args.robots, 'rss_growth_after_warmup': growth,
              'rss_mb_at_warmup_end': after[0]['rss_mb'] if after else {},
              'rss_mb_final': final.get('rss_mb', {}),
              'mean_cpu_percent': {n: round(sum(s['cpu_percent'][n] for s in samples)
                                            / len(samples), 1) for n in names} if samples
              else {},
              # counted once the agent had stopped and the trainer had taken the rest
              'transitions_sent': drained.get('transitions_sent'),
              'transitions_seen_here': drained.get('transitions_seen_here'),
              'transitions_received': drained.get('transitions_received'),
              'sent_before_the_trainer_matched': drained.get('sent_before_the_trainer_matched'),
              'sequence_gaps': drained.get('sequence_gaps'),
              'trainer_lost': drained.get('trainer_lost'),
              'drain_waited_s': drained.get('waited_s'),
              'gradient_steps': final.get('gradient_steps'),
              'final_success_rate': final.get('success_rate'),
              'checkpoint_writes': final.get('checkpoint_writes'),
              'exit_codes': codes, 'events': events, 'bag_splits': splits,
              'criteria': criteria, 'passed': all(criteria.values()), 'samples': samples}
    (out / 'soak_report.json').write_text(json.dumps(report, indent=2))
    if samples:
        plot_rss(samples, names, warmup, out / 'rss.png')
    return report


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--minutes', type=float, default=60.0)
    ap.add_argument('--out', default='runs/soak')
    ap.add_argument('--sample', type=float, default=10.0, help='seconds between samples')
    ap.add_argument('--warmup-minutes', type=float, default=None)
    ap.add_argument('--max-rss-growth', type=float, default=0.10,
                    help='fraction of the RSS at the end of the warm-up')
    ap.add_argument('--robots', type=int, default=1)
    ap.add_argument('--split-mb', type=int, default=64, help='bag split size, MB')
    ap.add_argument('--checkpoint-every', type=int, default=2000,
                    help="the trainer's checkpoint_every (updates; its default)")
    ap.add_argument('--seed', type=int, default=0)
    ap.add_argument('--drain-timeout', type=float, default=30.0,
                    help='seconds to wait, once the agent has stopped, for the trainer to '
                    'account for every transition sent')
    ap.add_argument('--progress', action='store_true', help='a line per sample')
    args = ap.parse_args(sys.argv[1:] if argv is None else argv)
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    os.environ.setdefault('ROS_DOMAIN_ID', str(random.SystemRandom().randint(1, 100)))
    report = run(args)
    summary = {k: v for k, v in report.items() if k not in ('samples', 'bag_splits')}
    summary['bag_splits'] = [f"{s['split']}: {s.get('messages', s.get('error'))}"
                             for s in report['bag_splits']]
    print(json.dumps(summary, indent=2))
    for name, ok in report['criteria'].items():
        print(f"soak: {name.replace('_', ' ')}: {'yes' if ok else 'NO'}")
    print(f"soak: {'passed' if report['passed'] else 'FAILED'}; {args.out}/soak_report.json, "
          f'{args.out}/rss.png')
    return 0 if report['passed'] else 1


if __name__ == '__main__':
    sys.exit(main())
