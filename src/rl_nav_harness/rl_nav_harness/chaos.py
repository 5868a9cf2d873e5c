"""chaos (make chaos, CYCLES=20): simulator, agent, trainer and recorder train together
while, at random times, one of them (drawn so that each is hit in turn) is killed with
SIGKILL or SIGTERM and started again with the same command line, as a supervisor does
(systemd Restart=, launch respawn, compose restart:).

    chaos --cycles 20 --out runs/chaos

Each cycle is checked and timed. Before the restart: a killed trainer's checkpoint.pt loads
(torch.load, weights_only), a killed recorder's finished splits read back. Recovery is
complete when, within --recovery-timeout:

  - trainer: the new trainer reports, publishes weights numbered above every earlier
    version, and agents act with them;
  - agent: the new agent sends transitions (its sequence numbers start again) chosen with
    the latest published policy;
  - sim: transitions flow again from the new simulator;
  - recorder: transitions flow and the restarted recorder opens a new split; the split a
    SIGKILL cut short is renamed <split>.unfinished.

Transitions lost in a cycle (the trainer's own count of sequence gaps, from the kill to the
next kill; a resumed trainer counts from its checkpoint) must stay within what was in
flight: for a trainer kill, what it took after its checkpoint plus what agents sent before
the new trainer's first report; for any other kill, none. At the end every process is
stopped, every split read back, and <out>/chaos_report.json and <out>/chaos_report.md (a
table of the kills and their recoveries) written; the exit code says whether every
criterion held.
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import random
import shutil
import signal
import subprocess
import sys
import time

from rl_nav_tools.run.launcher import Launcher
from rl_nav_harness.chaos_report import VICTIMS, cycle_losses, markdown, run_criteria
from rl_nav_harness.run_watch import Watch, read_splits

SIGNALS = {'SIGKILL': signal.SIGKILL, 'SIGTERM': signal.SIGTERM}


def specs(args, out: pathlib.Path) -> dict:
    """name -> (package, executable, ROS arguments, niceness): the supervisor's units."""
    robots = ("['" + "','".join(f'robot_{i}' for i in range(args.robots)) + "']"
              if args.robots > 1 else "['']")
    return {
        'sim': ('rl_nav_sim', 'sim_node', [
            '-p', f'seed:={args.seed}', '-p', f'n_robots:={args.robots}'], 5),
        'recorder': ('rl_nav_tools', 'recorder_node', [
            '-p', f"output:={out / 'bag'}", '-p', 'append:=true',
            '-p', f'split_max_bytes:={args.split_mb << 20}', '-p', 'use_sim_time:=true'], 0),
        'trainer': ('rl_nav_agent', 'trainer_node', [
            '-p', f"run_dir:={out / 'trainer'}", '-p', f'seed:={args.seed}',
            '-p', 'hidden:=[128,128]', '-p', f'checkpoint_every:={args.checkpoint_every}',
            '-p', 'use_sim_time:=true'], 0),
        'agent': ('rl_nav_agent', 'agent_node', [
            '-p', f'seed:={args.seed}', '-p', 'use_sim_time:=true',
            '-p', f'robots:={robots}'], 5),
    }


def checkpoint_state(checkpoint: pathlib.Path) -> dict:
    """What a trainer's checkpoint holds (loads, version, counts) and how many torn
    temporaries lie beside it."""
    from rl_nav_agent.training.checkpoint import CheckpointError, load_checkpoint
    torn = len(list(checkpoint.parent.glob(checkpoint.name + '.*.tmp')))
    try:
        state = load_checkpoint(checkpoint)
        return {'loads': True, 'version': int(state['version']),
                'env_steps': int(state['env_steps']), 'lost': int(state.get('lost', 0)),
                'updates': int(state['algo']['updates']), 'torn_temporaries': torn}
    except (CheckpointError, FileNotFoundError, KeyError) as exc:
        return {'loads': False, 'error': str(exc)[:200], 'torn_temporaries': torn}


def newest_split(bag: pathlib.Path) -> int:
    """The index of the recorder's newest split, -1 with none."""
    from rl_nav_agent.bags.writer import split_index
    return max((split_index(p) for p in bag.iterdir()), default=-1) if bag.exists() else -1


def recovered(w: Watch, name: str, before: dict, restart_t: float, newest: int) -> bool:
    """Whether the process `name`, restarted at restart_t, has recovered (the module's
    docstring) by what the watch saw; before: the watch's figures at the kill; newest:
    the recorder's newest split now."""
    flowing = w.last_transition_t is not None and w.last_transition_t > restart_t
    if name == 'trainer':
        new_stats = bool(w.stats_log) and w.stats_log[-1][0] > restart_t
        newer = w.published is not None and w.published[1] > restart_t \
            and w.published[0] > before['published']
        return new_stats and newer and flowing and \
            w.acting_version is not None and w.acting_version >= w.published[0]
    latest = w.published[0] if w.published else 0
    acting = flowing and w.acting_version is not None and w.acting_version >= latest
    if name == 'agent':
        return acting and w.restarts > before['restarts']
    if name == 'recorder':
        return acting and newest > before['newest_split']
    # sim: steps of the new simulator, whose clock started again from 0
    return acting and w.last_stamp_ns is not None and before['stamp'] is not None \
        and w.last_stamp_ns < before['stamp']


class Chaos:
    def __init__(self, args):
        self.args = args
        self.out = pathlib.Path(args.out)
        self.rng = random.Random(args.seed)               # who and how
        self.when = random.Random(args.seed + 1)          # how long between kills
        self.launcher = Launcher(self.out / 'logs')
        self.units = specs(args, self.out)
        self.watch = Watch('chaos_monitor', weights=True)
        self.checkpoint = self.out / 'trainer' / 'checkpoint.pt'
        self.started = time.monotonic()
        self.unplanned = []              # processes that exited without being killed
        self._deck, self._complement = [], None

    def now(self) -> float:
        return round(time.monotonic() - self.started, 2)

    def start(self, name: str):
        package, executable, ros_args, nice = self.units[name]
        self.launcher.start(name, package, executable, ros_args=ros_args, nice=nice)

    def spin(self, seconds: float):
        """Watch the topics for a while; a process that died unbidden is noted and restarted
        (the supervisor would)."""
        self.watch.spin(seconds)
        for name in VICTIMS:
            if name in self.launcher.procs and not self.launcher.running(name):
                code = self.launcher.procs[name].returncode
                self.unplanned.append({'t': self.now(), 'process': name, 'exit_code': code})
                print(f'chaos: {name} exited on its own (code {code}); restarting', flush=True)
                self.start(name)

    def wait_until(self, condition, timeout: float) -> float | None:
        """Seconds until condition() held, or None at timeout."""
        start = time.monotonic()
        while time.monotonic() - start < timeout:
            if condition():
                return time.monotonic() - start
            self.spin(0.1)
        return None

    def draw(self) -> tuple[str, str]:
        """Each process once per round, in random order; half of a round's kills are
        SIGKILL, and the next round gives each process the other signal, so that every two
        rounds each process has had both."""
        if not self._deck:
            kinds = self._complement or self.rng.sample(
                ['SIGKILL', 'SIGTERM'] * (len(VICTIMS) // 2), len(VICTIMS))
            pairs = list(zip(VICTIMS, kinds))
            self._complement = None if self._complement else [
                'SIGTERM' if k == 'SIGKILL' else 'SIGKILL' for k in kinds]
            self.rng.shuffle(pairs)
            self._deck = pairs
        return self._deck.pop()

    # ---- one cycle --------------------------------------------------------------------
    def kill(self, name: str, signame: str) -> tuple[int | None, float]:
        """Signal the process group; (exit code, seconds to exit). A SIGTERM not obeyed
        within 30 s is followed by SIGKILL (exit code then -9)."""
        proc = self.launcher.procs.pop(name)
        t0 = time.monotonic()
        os.killpg(proc.pid, SIGNALS[signame])
        try:
            proc.wait(30.0)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(10.0)
        return proc.returncode, round(time.monotonic() - t0, 2)

    def cycle(self, index: int) -> dict:
        name, signame = self.draw()
        w = self.watch
        before = {'t': self.now(), 'sent': w.sent, 'restarts': w.restarts,
                  'published': w.published[0] if w.published else 0,
                  'stamp': w.last_stamp_ns,
                  'newest_split': newest_split(self.out / 'bag'),
                  'stats_index': len(w.stats_log),
                  'trainer_gradient_steps': w.stats.gradient_steps if w.stats else 0}
        kill_t = time.monotonic()
        code, exit_s = self.kill(name, signame)
        record = {'cycle': index, 't': before['t'], 'process': name, 'signal': signame,
                  'exit_code': code, 'exit_s': exit_s}
        if name == 'trainer':
            record['checkpoint'] = ckpt = checkpoint_state(self.checkpoint)
            # a trainer stopped by SIGTERM checkpoints on its way out
            record['checkpoint_current'] = ckpt.get('updates', -1) >= \
                before['trainer_gradient_steps']
        if name == 'recorder':
            splits = read_splits(self.out / 'bag')
            finished = [s for s in splits if 'set_aside' not in s]
            record['finished_splits_readable'] = all(s['readable'] for s in finished)
            record['cut_short'] = [s['split'] for s in splits
                                   if 'set_aside' in s and not s['set_aside']]
        self.spin(self.args.restart_delay)
        restart_t = time.monotonic()
        self.start(name)
        took = self.wait_until(lambda: recovered(w, name, before, restart_t,
                                                 newest_split(self.out / 'bag')),
                               self.args.recovery_timeout)
        record['recovered'] = took is not None
        record['recovery_s'] = round(time.monotonic() - kill_t, 2) if took is not None \
            else None
        record['sent_before_first_report'] = None
        if name == 'trainer':
            firsts = [s for s in w.stats_log[before['stats_index']:] if s[0] > restart_t]
            if firsts:
                record['sent_before_first_report'] = firsts[0][1] - before['sent']
                record['resumed_gradient_steps'] = int(firsts[0][3].gradient_steps)
                record['resumed_policy_version'] = w.published[0] if w.published else None
        record['_window'] = (before['stats_index'], before['sent'])
        return record

    # ---- the run ----------------------------------------------------------------------
    def run(self) -> dict:
        args = self.args
        cycles, codes = [], {}
        try:
            for name in ('sim', 'recorder', 'trainer', 'agent'):
                self.start(name)
            warm = self.wait_until(lambda: self.checkpoint.exists() and self.watch.published
                                   is not None and self.watch.published[0] > 0,
                                   args.warmup_timeout)
            if warm is None:
                raise RuntimeError(f'no checkpoint and no policy after {args.warmup_timeout} s '
                                   f"of training; see {self.out / 'logs'}")
            for i in range(args.cycles):
                self.spin(self.when.uniform(args.min_gap, args.max_gap))
                record = self.cycle(i + 1)
                cycles.append(record)
                print(f"chaos: [{record['t']:7.1f} s] cycle {i + 1}/{args.cycles}: "
                      f"{record['signal']} {record['process']} (exit {record['exit_code']}), "
                      + (f"recovered in {record['recovery_s']} s" if record['recovered']
                         else 'NOT recovered'), flush=True)
            self.spin(args.min_gap)          # the last cycle's window
            # a resumed trainer first refills learning_starts transitions (its replay
            # buffer is not in the checkpoint): on a slow machine that outlasts the window,
            # so wait (bounded) until it updates again before the final stop
            resumed = [c['resumed_gradient_steps'] for c in cycles
                       if c.get('resumed_gradient_steps') is not None]
            if resumed:
                self.wait_until(lambda: self.watch.stats is not None and
                                self.watch.stats.gradient_steps > max(resumed),
                                args.recovery_timeout)
            codes = self.stop_all()
        except KeyboardInterrupt:
            print('chaos: interrupted; stopping and reporting the cycles done', flush=True)
            codes = self.stop_all()
        finally:
            self.launcher.stop_all()
            self.watch.close()
        cycle_losses(cycles, self.watch.stats_log, self.args.in_transit)
        return self.report(cycles, codes)

    def stop_all(self) -> dict:
        codes = {}
        for name in ('agent', 'trainer', 'recorder', 'sim'):
            self.watch.spin(0.5)
            codes[name] = self.launcher.stop(name)
        return codes

    def report(self, cycles: list[dict], codes: dict) -> dict:
        w = self.watch
        splits = read_splits(self.out / 'bag')
        final = checkpoint_state(self.checkpoint)
        criteria = run_criteria(cycles, w, splits, final, self.unplanned, codes)
        recoveries = [c['recovery_s'] for c in cycles if c['recovered']]
        report = {
            'cycles': cycles, 'unplanned_exits': self.unplanned, 'exit_codes': codes,
            'transitions_sent': w.sent, 'sequence_gaps': w.gaps,
            'publisher_restarts': w.restarts,
            'trainer': {'env_steps': w.stats.env_steps if w.stats else 0,
                        'gradient_steps': w.stats.gradient_steps if w.stats else 0,
                        'transitions_lost': w.stats.transitions_lost if w.stats else 0,
                        'success_rate': round(w.stats.success_rate, 3) if w.stats else 0.0},
            'final_checkpoint': final,
            'recovery_s': {'median': sorted(recoveries)[len(recoveries) // 2]
                           if recoveries else None,
                           'max': max(recoveries) if recoveries else None},
            'set_aside_splits': [s['split'] for s in splits if s.get('set_aside')],
            'bag_splits': splits, 'criteria': criteria, 'passed': all(criteria.values()),
            'ran_s': self.now(), 'args': vars(self.args)}
        (self.out / 'chaos_report.json').write_text(json.dumps(report, indent=2))
        (self.out / 'chaos_report.md').write_text(markdown(report))
        return report


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--cycles', type=int, default=20)
    ap.add_argument('--out', default='runs/chaos')
    ap.add_argument('--min-gap', type=float, default=10.0,
                    help='fewest seconds from a recovery to the next kill')
    ap.add_argument('--max-gap', type=float, default=30.0)
    ap.add_argument('--restart-delay', type=float, default=1.0,
                    help="seconds before the supervisor starts a killed process (systemd's "
                    'RestartSec)')
    ap.add_argument('--recovery-timeout', type=float, default=90.0)
    ap.add_argument('--warmup-timeout', type=float, default=180.0,
                    help='seconds allowed for the first checkpoint and policy')
    ap.add_argument('--checkpoint-every', type=int, default=1000,
                    help="the trainer's checkpoint_every (updates)")
    ap.add_argument('--in-transit', type=int, default=200,
                    help='transitions allowed in transit when a report is taken')
    ap.add_argument('--robots', type=int, default=1)
    ap.add_argument('--split-mb', type=int, default=16, help='bag split size, MB')
    ap.add_argument('--seed', type=int, default=0, help='seeds the kills and the training')
    args = ap.parse_args(sys.argv[1:] if argv is None else argv)
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    os.environ.setdefault('ROS_DOMAIN_ID', str(random.SystemRandom().randint(1, 100)))
    out = pathlib.Path(args.out)
    if out.exists():
        shutil.rmtree(out)
    out.mkdir(parents=True)
    report = Chaos(args).run()
    print(markdown(report))
    print(json.dumps({k: report[k] for k in ('transitions_sent', 'sequence_gaps',
                                             'publisher_restarts', 'trainer',
                                             'recovery_s', 'set_aside_splits')}, indent=2))
    print(f"chaos: {'passed' if report['passed'] else 'FAILED'}; {out}/chaos_report.json, "
          f'{out}/chaos_report.md')
    return 0 if report['passed'] else 1


if __name__ == '__main__':
    sys.exit(main())
