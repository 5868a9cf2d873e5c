"""fuzz (make fuzz): hostile messages to every topic and service the nodes read.

    fuzz --out runs/fuzz [--repeat 20] [--cases scan_,odom_nan_pose]

Starts real processes (runs/fuzz/logs/): agent_node, trainer_node, planner_node (planning
on scans), viz_node and recorder_node under the namespace /fz, with this program as their
simulator (it publishes scan, odom and goal_pose and reads the agent's cmd_vel and the
planner's plans), and sim_node under /fzsim. After a
warm-up of valid steps it sends each case of fuzz/cases.py `--repeat` times, then valid
steps again, and checks for every case:

  alive      every process is still running;
  logged     each node that reads the input wrote a warning or error line meanwhile (the
             line is in the table: why it skipped the message);
  goes on    the agent answers the next valid steps with finite commands, the trainer
             keeps taking the agent's transitions, the planner plans for the next goal,
             sim_node steps and resets on valid input;
  bounded    no process grew by more than --max-rss-growth MB over the whole run;
  finite     every command the agent sent is finite, and the trainer's checkpoint at the
             end holds only finite numbers (nothing non-finite reached the learner).

It writes <out>/fuzz_report.json and prints the table (markdown); exit code 0 only when
every check of every case passed.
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

import rclpy
from geometry_msgs.msg import PoseStamped, Twist
from nav_msgs.msg import Odometry, Path
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import LaserScan

from rl_nav_msgs.msg import PolicyWeights, TrainingStats, Transition, TransitionBatch
from rl_nav_msgs.srv import ResetEpisode
from rl_nav_harness.fuzz.cases import CASES, valid_odom, valid_scan
from rl_nav_tools.run.launcher import Launcher

RELIABLE = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
TYPES = {'scan': LaserScan, 'odom': Odometry, 'policy_weights': PolicyWeights,
         'transitions': Transition, 'transition_batches': TransitionBatch}
STEP_NS = 100_000_000          # 0.1 s of fake simulator time per step
OPEN_RANGE = 3.0               # every valid beam's range, m: the goal, 1.5-2 m ahead, is in
#                                the open, so the planner finds a plan to it
WARN_PERIOD = 0.1              # the nodes' warning throttle, short: cases follow closely


def rss_mb(pid: int) -> float:
    try:
        for line in pathlib.Path(f'/proc/{pid}/status').read_text().splitlines():
            if line.startswith('VmRSS:'):
                return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return math.nan


# Complaints the fuzzer itself sets off whatever the case: its policy_weights publisher is a
# second one on the domain, which the trainer reports. They are never a case's evidence.
NOT_EVIDENCE = ('other publisher(s) of policy_weights',)


class LogTail:
    """New warning/error lines of a process log since the last mark (less NOT_EVIDENCE)."""

    def __init__(self, path: pathlib.Path):
        self.path, self.offset = path, 0

    def mark(self):
        self.offset = self.path.stat().st_size if self.path.exists() else 0

    def new_complaints(self) -> list[str]:
        if not self.path.exists():
            return []
        with open(self.path, 'rb') as f:
            f.seek(self.offset)
            text = f.read().decode(errors='replace')
        return [line.strip() for line in text.splitlines()
                if ('[WARN]' in line or '[ERROR]' in line or 'WARNING' in line)
                and not any(noise in line for noise in NOT_EVIDENCE)]


class Traffic:
    """The fuzzer's own side of DDS: it plays the agent's simulator under /fz (scan, odom,
    goal_pose out; cmd_vel in), sends the hostile messages and drives sim_node under /fzsim."""

    def __init__(self):
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node('fuzzer', context=self.context)
        self.executor = rclpy.executors.SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.pubs = {name: self.node.create_publisher(kind, f'/fz/{name}', RELIABLE)
                     for name, kind in TYPES.items()}
        self.pubs['policy_weights'] = self.node.create_publisher(
            PolicyWeights, '/fz/policy_weights', LATCHED)
        self.goal_pub = self.node.create_publisher(PoseStamped, '/fz/goal_pose', LATCHED)
        self.sim_cmd = self.node.create_publisher(Twist, '/fzsim/cmd_vel', RELIABLE)
        self.sim_reset = self.node.create_client(ResetEpisode, '/fzsim/reset')
        self.commands, self.nonfinite_commands = 0, 0
        self.sim_odoms = 0
        self.plans = 0                  # plans the planner published
        self.stats = None
        self.node.create_subscription(Twist, '/fz/cmd_vel', self._on_cmd, RELIABLE)
        self.node.create_subscription(Odometry, '/fzsim/odom', self._on_sim_odom, RELIABLE)
        self.node.create_subscription(Path, '/fz/plan', self._on_plan, RELIABLE)
        self.node.create_subscription(TrainingStats, '/fz/training_stats',
                                      lambda m: setattr(self, 'stats', m), RELIABLE)
        self.step = 1
        self.x = 1.0
        self.goals = 0

    def new_goal(self):
        """A fresh goal: the agent (no reset service) starts its next episode there."""
        self.goals += 1
        goal = PoseStamped()
        goal.header.frame_id = 'odom'
        goal.pose.position.x, goal.pose.position.y = 3.0, 1.0 + 0.01 * (self.goals % 2)
        self.goal_pub.publish(goal)

    def spin(self, seconds: float):
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=min(0.02, max(deadline - time.monotonic(), 0)))

    def _on_cmd(self, msg: Twist):
        self.commands += 1
        if not (math.isfinite(msg.linear.x) and math.isfinite(msg.angular.z)):
            self.nonfinite_commands += 1

    def _on_sim_odom(self, _):
        self.sim_odoms += 1

    def _on_plan(self, msg: Path):
        self.plans += len(msg.poses) > 0

    def stamp(self) -> int:
        return self.step * STEP_NS

    def valid_steps(self, n: int) -> int:
        """n steps of the fake simulator, each waiting for the agent's command; how many
        the agent answered."""
        answered = 0
        for _ in range(n):
            before = self.commands
            self.x = 1.0 + 0.5 * math.sin(self.step / 50.0)
            stamp = self.stamp()
            self.pubs['scan'].publish(valid_scan(stamp, value=OPEN_RANGE))
            self.pubs['odom'].publish(valid_odom(stamp, self.x, 1.0))
            self.step += 1
            deadline = time.monotonic() + 0.5
            while self.commands == before and time.monotonic() < deadline:
                self.executor.spin_once(timeout_sec=0.01)
            answered += self.commands > before
        return answered

    def send(self, case):
        stamp = self.stamp()
        if case.target == 'reset':
            future = self.sim_reset.call_async(case.make(stamp))
            rclpy.spin_until_future_complete(self.node, future, self.executor, timeout_sec=10)
            return future.result()
        if case.target == 'cmd_vel':
            self.sim_cmd.publish(case.make(stamp))
            return None
        if case.target == 'goal_pose':          # replaced by the next valid goal (latched)
            self.goal_pub.publish(case.make(stamp))
            return None
        msg = case.make(stamp)
        self.pubs[case.target].publish(msg)
        if case.paired:                   # the other half of the step, valid
            other = 'odom' if case.target == 'scan' else 'scan'
            self.pubs[other].publish(valid_odom(stamp, self.x, 1.0) if other == 'odom'
                                     else valid_scan(stamp, value=OPEN_RANGE))
            self.step += 1
        return None

    def sim_works(self) -> bool:
        """sim_node resets with a valid request and steps on a valid command."""
        future = self.sim_reset.call_async(ResetEpisode.Request(use_seed=True, seed=5))
        rclpy.spin_until_future_complete(self.node, future, self.executor, timeout_sec=10)
        ok = future.result() is not None and future.result().success
        before = self.sim_odoms
        for _ in range(5):
            cmd = Twist()
            cmd.linear.x = 0.1
            self.sim_cmd.publish(cmd)
            self.spin(0.1)
        return ok and self.sim_odoms > before

    def close(self):
        self.node.destroy_node()
        rclpy.shutdown(context=self.context)


class Harness:
    def __init__(self, args):
        self.args = args
        self.out = pathlib.Path(args.out)
        if self.out.exists():
            shutil.rmtree(self.out)
        self.out.mkdir(parents=True)
        self.launcher = Launcher(self.out / 'logs')
        self.t = Traffic()

    # ---- processes --------------------------------------------------------------------
    def start(self):
        ns = ['-r', '__ns:=/fz']
        run_dir = self.out / 'trainer'
        self.launcher.start('agent', 'rl_nav_agent', 'agent_node', ros_args=ns + [
            '-p', 'use_reset:=false', '-p', 'goal_source:=topic', '-p', 'use_contact:=scan',
            '-p', f'warn_period:={WARN_PERIOD}'])
        self.launcher.start('trainer', 'rl_nav_agent', 'trainer_node', ros_args=ns + [
            '-p', f'run_dir:={run_dir}', '-p', 'learning_starts:=64', '-p', 'batch_size:=32',
            '-p', 'hidden:=[32,32]', '-p', 'publish_every:=50', '-p', 'checkpoint_every:=200',
            '-p', 'stats_period:=0.5', '-p', f'warn_period:={WARN_PERIOD}'])
        self.launcher.start('planner', 'rl_nav_agent', 'planner_node', ros_args=ns + [
            '-p', 'map_source:=scans', '-p', f'warn_period:={WARN_PERIOD}'])
        self.launcher.start('viz', 'rl_nav_tools', 'viz_node', ros_args=ns + [
            '-p', 'port:=0', '-p', f'warn_period:={WARN_PERIOD}'])
        self.launcher.start('recorder', 'rl_nav_tools', 'recorder_node', ros_args=ns + [
            '-p', f"output:={self.out / 'bag'}", '-p', "topics:=['scan','odom']"])
        self.launcher.start('sim', 'rl_nav_sim', 'sim_node', ros_args=[
            '-r', '__ns:=/fzsim', '-p', f'warn_period:={WARN_PERIOD}'])
        self.tails = {name: LogTail(self.out / 'logs' / f'{name}.log')
                      for name in self.launcher.procs}
        self.t.new_goal()
        deadline = time.monotonic() + 60
        while (self.t.node.count_subscribers('/fz/scan') < 4
               or not self.t.sim_reset.service_is_ready()):
            if time.monotonic() > deadline:
                raise SystemExit('fuzz: nodes did not come up; see ' + str(self.out / 'logs'))
            self.t.spin(0.2)

    def pids(self) -> dict:
        return {name: proc.pid for name, proc in self.launcher.procs.items()}

    def alive(self) -> dict:
        return {name: self.launcher.running(name) for name in self.launcher.procs}

    def settle(self, case, seconds: float):
        """Spin until every node that reads the case's input has logged why it skipped it
        (since the case began), or for at most `seconds` (a node that never says fails
        the case's `logged` check after them); then for the nodes' warning throttle
        (WARN_PERIOD), so that the next case's complaint, often of the same kind (two
        stamps before the last step), is not held back by this one's."""
        deadline = time.monotonic() + seconds
        while not all(self.tails[r].new_complaints() for r in case.readers) and \
                time.monotonic() < deadline:
            self.t.spin(0.02)
        self.t.spin(1.5 * WARN_PERIOD)

    # ---- the run ------------------------------------------------------------------------
    def run(self) -> dict:
        self.start()
        warm = self.t.valid_steps(self.args.warmup)
        # the memory base once the trainer learns (its replay buffer, committed when the
        # first transition arrives, and its optimisers exist): on a slow machine the warm-up
        # can end before the trainer has taken anything, and growth would count them
        deadline = time.monotonic() + 60.0
        while not (self.t.stats and self.t.stats.gradient_steps > 0) and \
                time.monotonic() < deadline:
            self.t.valid_steps(2)
        self.t.spin(1.0)
        base_rss = {n: rss_mb(pid) for n, pid in self.pids().items()}
        rows = []
        wanted = [c for c in CASES if not self.args.cases or any(
            c.name.startswith(prefix) for prefix in self.args.cases.split(','))]
        for case in wanted:
            for tail in self.tails.values():
                tail.mark()
            env_steps = self.t.stats.env_steps if self.t.stats else 0
            count = getattr(self.t.stats, case.counted, 0) if case.counted else 0
            replies = []
            for _ in range(self.args.repeat):
                replies.append(self.t.send(case))
                self.t.spin(0.01)
            self.settle(case, 0.5)
            self.t.new_goal()                    # a collision or goal ends the agent's episode
            plans = self.t.plans
            answered = self.t.valid_steps(self.args.after)
            if {'trainer', 'sim'} & set(case.readers):   # a statistics period of the
                self.settle(case, 1.0)             # trainer; the simulator logs as it steps
            alive = self.alive()
            said = {reader: self.tails[reader].new_complaints() for reader in case.readers}
            goes_on = {}
            if 'agent' in case.readers:
                goes_on['agent'] = answered >= self.args.after // 2
            if 'viz' in case.readers:
                goes_on['viz'] = alive['viz']
            if 'planner' in case.readers:            # a plan for the new goal (a loaded
                deadline = time.monotonic() + 10.0   # machine: some steps more)
                while self.t.plans <= plans and time.monotonic() < deadline:
                    self.t.valid_steps(2)
                goes_on['planner'] = self.t.plans > plans
            if 'trainer' in case.readers:            # (a huge batch takes a while to read)
                deadline = time.monotonic() + 15.0
                while not (self.t.stats and self.t.stats.env_steps > env_steps) and \
                        time.monotonic() < deadline:
                    self.t.valid_steps(2)
                goes_on['trainer'] = bool(self.t.stats and self.t.stats.env_steps > env_steps)
                if case.counted:                     # and it says so in its statistics
                    goes_on[case.counted] = bool(
                        self.t.stats and getattr(self.t.stats, case.counted) > count)
            if 'sim' in case.readers:
                goes_on['sim'] = self.t.sim_works()
                answers = [r for r in replies if r is not None]
                if answers:                       # a service: the reply says why (or what)
                    said['sim'] = said['sim'] + [
                        f'reply: success={answers[0].success}, {answers[0].message}']
            row = case_row(case, alive, said, goes_on)
            rows.append(row)
            print(f"fuzz: {case.name:32s} {'ok' if row['passed'] else 'FAILED'}  "
                  f"{json.dumps({k: row[k] for k in ('logged', 'goes_on', 'dead')})}",
                  flush=True)
            if not row['alive']:
                break
        end_rss = {n: rss_mb(pid) for n, pid in self.pids().items()}
        self.launcher.stop('agent')
        trainer_finite = self.stop_trainer_and_check()
        report = {
            'cases': rows, 'repeat': self.args.repeat, 'warmup_answered': warm,
            'rss_mb_after_warmup': {n: round(v, 1) for n, v in base_rss.items()},
            'rss_growth_mb': {n: round(end_rss[n] - base_rss[n], 1) for n in base_rss},
            'agent_commands': self.t.commands, 'nonfinite_commands': self.t.nonfinite_commands,
            'trainer_checkpoint_finite': trainer_finite}
        return verdict(report, self.args.max_rss_growth, len(wanted))

    def stop_trainer_and_check(self) -> bool:
        """Stop the trainer (it writes its checkpoint) and check every number in it."""
        from rl_nav_agent.training.checkpoint import load_checkpoint
        self.launcher.stop('trainer')
        path = self.out / 'trainer' / 'checkpoint.pt'
        return path.exists() and all_finite(load_checkpoint(path))

    def close(self):
        self.launcher.stop_all()
        self.t.close()


def all_finite(value) -> bool:
    """Every floating-point number in a checkpoint (tensors, dicts, lists) is finite."""
    import torch
    if isinstance(value, torch.Tensor):
        return bool(torch.isfinite(value).all()) if value.is_floating_point() else True
    if isinstance(value, dict):
        return all(all_finite(v) for v in value.values())
    if isinstance(value, (list, tuple)):
        return all(all_finite(v) for v in value)
    if isinstance(value, float):
        return math.isfinite(value)
    return True


def case_row(case, alive: dict, said: dict, goes_on: dict) -> dict:
    """A case's row: passed when every process lives, every reader logged it and each
    went on."""
    row = {'case': case.name, 'target': case.target, 'what': case.what,
           'alive': all(alive.values()), 'dead': [n for n, a in alive.items() if not a],
           'logged': {r: bool(lines) for r, lines in said.items()},
           'said': {r: (lines[0][-200:] if lines else '') for r, lines in said.items()},
           'goes_on': goes_on}
    row['passed'] = row['alive'] and all(row['logged'].values()) and all(goes_on.values())
    return row


def verdict(report: dict, max_rss_growth: float, wanted: int) -> dict:
    """The report with rss_bounded and passed: every case ran and passed, memory stayed
    within max_rss_growth MB a process, no command and no checkpoint number was
    non-finite."""
    report['rss_bounded'] = all(g <= max_rss_growth for g in report['rss_growth_mb'].values()
                                if math.isfinite(g))
    report['passed'] = (all(r['passed'] for r in report['cases']) and report['rss_bounded']
                        and report['nonfinite_commands'] == 0
                        and report['trainer_checkpoint_finite']
                        and len(report['cases']) == wanted)
    return report


def table(report: dict) -> str:
    lines = ['| case | input | what is wrong | what the nodes did | passed |',
             '| --- | --- | --- | --- | --- |']
    for row in report['cases']:
        said = '; '.join(f"{node}: {text.split(']: ')[-1][:110]}" if text else
                         f'{node}: (nothing logged)' for node, text in row['said'].items())
        lines.append(f"| `{row['case']}` | `{row['target']}` | {row['what']} | "
                     f"{said.replace('|', '/')} | {'yes' if row['passed'] else '**no**'} |")
    return '\n'.join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--out', default='runs/fuzz')
    ap.add_argument('--repeat', type=int, default=20, help='sends of each hostile message')
    ap.add_argument('--warmup', type=int, default=200, help='valid steps first')
    ap.add_argument('--after', type=int, default=10, help='valid steps after each case')
    ap.add_argument('--cases', default='', help='comma-separated name prefixes (default all)')
    ap.add_argument('--max-rss-growth', type=float, default=200.0, help='MB per process')
    args = ap.parse_args(sys.argv[1:] if argv is None else argv)
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    os.environ.setdefault('ROS_DOMAIN_ID', str(random.SystemRandom().randint(1, 100)))
    harness = Harness(args)
    try:
        report = harness.run()
    finally:
        harness.close()
    (harness.out / 'fuzz_report.json').write_text(json.dumps(report, indent=2))
    print(table(report))
    print(json.dumps({k: v for k, v in report.items() if k != 'cases'}))
    print(f"fuzz: {'passed' if report['passed'] else 'FAILED'}; report in "
          f"{harness.out / 'fuzz_report.json'}")
    return 0 if report['passed'] else 1


if __name__ == '__main__':
    sys.exit(main())
