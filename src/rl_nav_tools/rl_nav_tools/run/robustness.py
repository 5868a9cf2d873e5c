"""robustness: how a trained policy copes with a real robot's sensors, timing and dynamics.

For a run folder (its checkpoint.pt, as `evaluate` loads it) or a policy file, success /
collision / timeout on held-out seeds at each level of each perturbation (rl_nav_sim/
perturbation.py and the simulators' own lidar and robot parameters), the clean level
first, in both simulator cores (nav_task.py: the agent's observation, episode and shield
code over sim_node's and kinematic_sim's cores). A goal is reached when the robot judges
it so by its odometry, as on a robot; goal_error_m is how far from the goal it truly was
then (odometry drift). Writes <out>/robustness.json (a row per simulator and level) and
robustness.png, and adds both to <out>/report.html when the folder is a demo run.

    robustness runs/demo                                     # make robustness
    robustness --policy policies/sac_random_obstacles.npz --out runs/shipped
    robustness runs/demo --episodes 20 --only wheel_slip,command_latency --jobs 2

The "realistic" levels are those a policy must survive on a robot (issue #31): 3 cm range
noise, 5 % dropped beams, 100 ms (one step) of control latency, 1 m/s^2 acceleration,
10 % wheel slip, 2 degrees of lidar yaw error, a 0.22 m footprint for a policy trained
for 0.18 m (with the agent's footprint_margin set to the difference, as DEPLOY.md says;
robot_radius shows the footprint without it).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import multiprocessing
import os
import pathlib
import sys
import tempfile
from dataclasses import dataclass

from rl_nav_agent.core.observation import parse_layout
from rl_nav_agent.core.policy import Policy
from rl_nav_agent.core.policy_file import load_policy
from rl_nav_agent.core.task import TaskConfig
from rl_nav_agent.training.checkpoint import load_checkpoint
from rl_nav_agent.training.learner import LearnerBase
from rl_nav_sim.kinematic.ray_lidar import RayLidarConfig
from rl_nav_sim.perturbation import PerturbationConfig
from rl_nav_sim.physics.lidar import LidarConfig

# name: (unit, levels, the realistic level or None, where it goes). where: 'perturbation'
# (a PerturbationConfig field), 'lidar' or 'robot' (the core's config field of that name),
# or a conversion: 'deg' (perturbation, degrees -> rad), 'ahead' (lidar_offset_error ahead),
# 'beams' (x the core's beam count), 'fov' (lidar fov, degrees), 'told' (the footprint
# radius, with the agent's footprint_margin set to its excess over the trained one's: how
# DEPLOY.md says to run a larger robot)
PERTURBATIONS = {
    'lidar_noise_std': ('m', (0.01, 0.03, 0.06), 0.03, 'lidar:noise_std'),
    'lidar_noise_fraction': ('per m', (0.01, 0.03), None, 'perturbation'),
    'lidar_dropout': ('of beams', (0.02, 0.05, 0.15), 0.05, 'perturbation'),
    'lidar_yaw_error': ('deg', (1.0, 2.0, 5.0), 2.0, 'deg'),
    'lidar_offset_error': ('m ahead', (0.05, 0.1), None, 'ahead'),
    'lidar_beams': ('x beams', (2.0, 0.5, 0.25), None, 'beams'),
    'lidar_fov': ('deg', (240.0, 180.0), None, 'fov'),
    'lidar_range_max': ('m', (2.5, 1.5), None, 'lidar:range_max'),
    'command_latency': ('steps of 0.1 s', (1, 2, 3), 1, 'perturbation'),
    'period_jitter': ('of the period', (0.1, 0.3), None, 'perturbation'),
    'odom_lag': ('steps', (1, 2), None, 'perturbation'),
    'acceleration_limit': ('m/s^2', (2.0, 1.0, 0.5), 1.0, 'perturbation'),
    'wheel_slip': ('of the command', (0.1, 0.2, 0.4), 0.1, 'perturbation'),
    'max_linear_velocity': ('m/s', (0.4, 0.3), None, 'robot:max_linear_velocity'),
    'robot_radius': ('m', (0.2, 0.22, 0.25), None, 'robot:radius'),
    'robot_radius_told': ('m, footprint_margin set', (0.2, 0.22, 0.25), 0.22, 'told'),
    'odom_drift_heading': ('rad/m', (0.02, 0.05), None, 'perturbation'),
    'odom_drift_scale': ('of the distance', (0.02, 0.05), None, 'perturbation'),
}
SIMULATORS = ('sim_node', 'kinematic_sim')
TRAINED_RADIUS = 0.18            # both simulators' default footprint, the policies' own
DEFAULT_LIDAR = {'sim_node': LidarConfig(), 'kinematic_sim': RayLidarConfig()}


@dataclass(frozen=True)
class Level:
    simulator: str
    perturbation: str             # 'clean' or a PERTURBATIONS name
    value: float = 0.0

    @property
    def realistic(self) -> bool:
        return (self.perturbation in PERTURBATIONS
                and PERTURBATIONS[self.perturbation][2] == self.value)

    def task(self) -> dict:
        """NavTask's options for this level."""
        if self.perturbation == 'clean':
            return {'core': self.simulator}
        where = PERTURBATIONS[self.perturbation][3]
        v, name = self.value, self.perturbation
        lidar = DEFAULT_LIDAR[self.simulator]
        kind, _, field = where.partition(':')
        task = {'core': self.simulator}
        if kind in ('lidar', 'robot'):
            task[kind] = {field: v}
        elif kind == 'beams':
            task['lidar'] = {'beams': max(int(round(lidar.beams * v)), 2)}
        elif kind == 'fov':
            task['lidar'] = {'fov': math.radians(v)}
        elif kind == 'deg':
            task['perturbation'] = PerturbationConfig(**{name: math.radians(v)})
        elif kind == 'told':
            task['robot'] = {'radius': v}
            task['footprint_margin'] = round(v - TRAINED_RADIUS, 6)
        elif kind == 'ahead':
            task['perturbation'] = PerturbationConfig(lidar_offset_error=(v, 0.0))
        else:
            task['perturbation'] = PerturbationConfig(**{name: v})
        return task


def levels(only=None, simulators=SIMULATORS) -> list[Level]:
    names = list(PERTURBATIONS) if not only else list(only)
    unknown = set(names) - set(PERTURBATIONS)
    if unknown:
        raise ValueError(f'no perturbation {sorted(unknown)} (there are {list(PERTURBATIONS)})')
    return [lv for sim in simulators for lv in
            [Level(sim, 'clean')] + [Level(sim, n, v) for n in names
                                     for v in PERTURBATIONS[n][1]]]


def load_run(run: str):
    """(policy, observation config, task config) of a policy file (.npz: the layout it
    carries, the default task) or a run folder (its checkpoint.pt and summary.json)."""
    from rl_nav_tools.run.demo import run_configs
    if str(run).endswith('.npz'):
        bundle, _ = load_policy(run)
        obs_cfg, task_cfg = parse_layout(bundle.observation_layout), TaskConfig()
    else:
        bundle = LearnerBase.policy_from_state(
            load_checkpoint(pathlib.Path(run) / 'checkpoint.pt'))
        obs_cfg, task_cfg = run_configs(run)     # the observation it was trained with
    policy = Policy(bundle.obs_dim, bundle.act_dim, backend='numpy')   # as agent_node acts
    policy.load(bundle)
    return policy, obs_cfg, task_cfg


_LOADED = {}


def measure(job) -> dict:
    """One row: (run, level, episodes, world) -> the level's rates."""
    from rl_nav_tools.learning.core_training import evaluate
    run, level, episodes, world = job
    if run not in _LOADED:
        _LOADED[run] = load_run(run)
    policy, obs_cfg, task_cfg = _LOADED[run]
    task = level.task()
    margin = task.pop('footprint_margin', None)
    if margin is not None:
        task_cfg = dataclasses.replace(task_cfg, footprint_margin=margin)
    result = evaluate(policy, episodes, obs_cfg, world, task_cfg, **task)
    unit = PERTURBATIONS.get(level.perturbation, ('', ))[0]
    return {'simulator': level.simulator, 'perturbation': level.perturbation,
            'value': level.value, 'unit': unit, 'episodes': episodes,
            'success_rate': result['success'], 'collision_rate': result['collision'],
            'timeout_rate': round(1.0 - result['success'] - result['collision'], 6),
            'goal_error_m': result.get('goal_error_m'), 'realistic': level.realistic}


def nested(rows: list[dict]) -> dict:
    """{simulator: {perturbation: {level index: row}}}: dotted keys for summary.json
    (index 0 is the clean level's, and each perturbation's first level)."""
    out = {}
    for r in rows:
        levels = out.setdefault(r['simulator'], {}).setdefault(r['perturbation'], {})
        levels[str(len(levels))] = {k: r[k] for k in ('value', 'unit', 'success_rate',
                                                      'collision_rate', 'timeout_rate',
                                                      'realistic')}
    return out


def breaks(rows: list[dict], success: float = 0.9, collision: float = 0.03) -> list[dict]:
    """The rows below the goal: success under `success` or collision over `collision`."""
    return [r for r in rows if r['success_rate'] < success or r['collision_rate'] > collision]


def plot(rows: list[dict], path: pathlib.Path):
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    names = [n for n in PERTURBATIONS if any(r['perturbation'] == n for r in rows)]
    cols = 4
    fig, axes = plt.subplots(max(math.ceil(len(names) / cols), 1), cols,
                             figsize=(3.2 * cols, 2.4 * max(math.ceil(len(names) / cols), 1)),
                             squeeze=False)
    for ax, name in zip(axes.flat, names):
        for sim, style in zip(SIMULATORS, ('-o', '--s')):
            clean = [r for r in rows if r['simulator'] == sim and r['perturbation'] == 'clean']
            mine = [r for r in rows if r['simulator'] == sim and r['perturbation'] == name]
            if not mine:
                continue
            x = ['clean'] + [f"{r['value']:g}" for r in mine]
            ax.plot(x, [r['success_rate'] * 100 for r in clean + mine], style, label=sim)
            for r, xi in zip(mine, x[1:]):
                if r['realistic']:
                    ax.axvline(xi, color='0.8', zorder=0)
        ax.axhline(90, color='r', lw=0.8, ls=':')
        ax.set_title(f'{name} ({PERTURBATIONS[name][0]})', fontsize=8)
        ax.set_ylim(0, 102)
        ax.tick_params(labelsize=7)
    for ax in list(axes.flat)[len(names):]:
        ax.axis('off')
    axes.flat[0].set_ylabel('success %')
    axes.flat[0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def write_json(path: pathlib.Path, data: dict):
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name, suffix='.tmp')
    with os.fdopen(fd, 'w') as f:
        json.dump(data, f, indent=1)
    os.replace(tmp, path)


def table(rows: list[dict]) -> str:
    out = ['| simulator | perturbation | level | success | collision | timeout | goal error | '
           'realistic |', '| --- | --- | --- | --- | --- | --- | --- | --- |']
    for r in rows:
        level = '-' if r['perturbation'] == 'clean' else f"{r['value']:g} {r['unit']}"
        error = '-' if r.get('goal_error_m') is None else f"{r['goal_error_m']:.2f} m"
        out.append(f"| {r['simulator']} | {r['perturbation']} | {level} | "
                   f"{r['success_rate']:.0%} | {r['collision_rate']:.0%} | "
                   f"{r['timeout_rate']:.0%} | {error} | {'yes' if r['realistic'] else ''} |")
    return '\n'.join(out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog='robustness', description=__doc__.splitlines()[0])
    ap.add_argument('run', nargs='?', help='a run folder with checkpoint.pt (results go in it)')
    ap.add_argument('--policy', help='a policy file (.npz) instead of a run folder')
    ap.add_argument('--out', help='folder for robustness.json and .png (default: the run)')
    ap.add_argument('--episodes', type=int, default=100, help='held-out seeds per level')
    ap.add_argument('--world', default='random_obstacles')
    ap.add_argument('--only', default='', help='comma-separated perturbations (default all)')
    ap.add_argument('--simulators', default=','.join(SIMULATORS))
    ap.add_argument('--jobs', type=int, default=1, help='processes (levels in parallel)')
    args = ap.parse_args(argv)
    source = args.policy or args.run
    if not source or (args.policy and args.run):
        ap.error('give a run folder or --policy, not both')
    out = pathlib.Path(args.out or args.run or '')
    if not args.out and args.policy:
        ap.error('--policy needs --out')
    if not args.policy and not (pathlib.Path(args.run) / 'checkpoint.pt').exists():
        print(f'robustness: {args.run}/checkpoint.pt not found (run make demo first)',
              file=sys.stderr)
        return 2
    sims = tuple(s for s in args.simulators.split(',') if s)
    if not sims or set(sims) - set(SIMULATORS):
        ap.error(f'--simulators: from {SIMULATORS}')
    try:
        todo = levels([n for n in args.only.split(',') if n], sims)
    except ValueError as exc:
        ap.error(str(exc))
    out.mkdir(parents=True, exist_ok=True)
    jobs = [(source, lv, args.episodes, args.world) for lv in todo]
    rows = []
    with multiprocessing.get_context('spawn').Pool(args.jobs) if args.jobs > 1 else \
            _Serial() as pool:
        for row in pool.imap(measure, jobs):
            print(json.dumps(row), flush=True)
            rows.append(row)
    broken = breaks([r for r in rows if r['realistic'] or r['perturbation'] == 'clean'])
    data = {'policy': str(source), 'world': args.world, 'episodes': args.episodes,
            'goal': 'clean and realistic levels: success >= 90 %, collision <= 3 %',
            'realistic_levels_met': not broken, 'rows': rows}
    write_json(out / 'robustness.json', data)
    plot(rows, out / 'robustness.png')
    print('\n' + table(rows))
    missed = ', '.join(f"{r['simulator']} {r['perturbation']} {r['value']:g}" for r in broken)
    print('\nclean and realistic levels: ' + (f'not met at {missed}' if broken else 'all met'))
    if (out / 'summary.json').exists():          # a demo run: into its summary and page
        from rl_nav_tools.run.report import write_report
        summary = json.loads((out / 'summary.json').read_text())
        summary['robustness'] = {'episodes': args.episodes, 'world': args.world,
                                 'realistic_levels_met': not broken, 'levels': nested(rows)}
        write_json(out / 'summary.json', summary)
        print(f'report: {write_report(out)}')
    print(f"wrote {out / 'robustness.json'}")
    return 0


class _Serial:
    """Pool's imap in this process (--jobs 1)."""

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False

    @staticmethod
    def imap(fn, items):
        return map(fn, items)


if __name__ == '__main__':
    sys.exit(main())
