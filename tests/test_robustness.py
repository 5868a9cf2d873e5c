"""The robustness command end to end on a small budget: a row per simulator and level
(the clean one first), the realistic levels flagged, rates that add up, the plot, and the
table in a demo run's summary.json and report page; bad arguments say what is wrong."""

import json
import subprocess
import sys

import pytest

from rl_nav_tools.run.robustness import PERTURBATIONS, Level, levels, main


def test_a_row_per_level_in_both_simulators_and_the_report(tmp_path, capsys):
    out = tmp_path / 'run'
    out.mkdir()
    (out / 'summary.json').write_text(json.dumps({'world': 'random_obstacles',
                                                  'algorithm': 'sac', 'eval': {}}))
    code = main(['--policy', 'policies/sac_random_obstacles.npz', '--out', str(out),
                 '--episodes', '3', '--only', 'command_latency,robot_radius'])
    assert code == 0
    data = json.loads((out / 'robustness.json').read_text())
    rows = data['rows']
    assert [(r['simulator'], r['perturbation'], r['value']) for r in rows] == [
        (s, p, v) for s in ('sim_node', 'kinematic_sim') for p, v in
        [('clean', 0.0), ('command_latency', 1), ('command_latency', 2),
         ('command_latency', 3), ('robot_radius', 0.2), ('robot_radius', 0.22),
         ('robot_radius', 0.25)]]
    assert [r['value'] for r in rows if r['realistic']] == [1, 1]
    for r in rows:
        assert r['episodes'] == 3
        assert r['success_rate'] + r['collision_rate'] + r['timeout_rate'] == pytest.approx(1)
    judged = [r for r in rows if r['realistic'] or r['perturbation'] == 'clean']
    assert data['realistic_levels_met'] == all(
        r['success_rate'] >= 0.9 and r['collision_rate'] <= 0.03 for r in judged)
    assert (out / 'robustness.png').stat().st_size > 10_000
    summary = json.loads((out / 'summary.json').read_text())
    latency = summary['robustness']['levels']['kinematic_sim']['command_latency']
    assert latency['0']['value'] == 1 and latency['2']['value'] == 3
    page = (out / 'report.html').read_text()
    assert '<h2>Robustness</h2>' in page
    assert 'data-key="robustness.levels.sim_node.robot_radius.1.success_rate"' in page
    printed = capsys.readouterr().out
    assert '| kinematic_sim | command_latency | 3 steps of 0.1 s |' in printed


def test_every_level_builds_its_simulator_task():
    every = levels()
    assert len(every) == 2 * (1 + sum(len(v[1]) for v in PERTURBATIONS.values()))
    realistic = {(lv.perturbation, lv.value) for lv in every if lv.realistic}
    assert realistic == {('lidar_noise_std', 0.03), ('lidar_dropout', 0.05),
                         ('lidar_yaw_error', 2.0), ('command_latency', 1),
                         ('acceleration_limit', 1.0), ('wheel_slip', 0.1),
                         ('robot_radius_told', 0.22)}
    told = Level('sim_node', 'robot_radius_told', 0.22).task()
    assert told['robot'] == {'radius': 0.22} and told['footprint_margin'] == 0.04
    assert Level('kinematic_sim', 'lidar_beams', 0.5).task()['lidar'] == {'beams': 108}
    assert Level('sim_node', 'lidar_beams', 0.5).task()['lidar'] == {'beams': 180}
    assert Level('sim_node', 'lidar_yaw_error', 2.0).task()[
        'perturbation'].lidar_yaw_error == pytest.approx(0.0349, abs=1e-4)
    with pytest.raises(ValueError, match='no perturbation'):
        levels(['gravity'])


def test_bad_arguments_are_named(tmp_path):
    def run(*args):
        return subprocess.run([sys.executable, '-m', 'rl_nav_tools.run.robustness', *args],
                              capture_output=True, text=True)
    missing = run(str(tmp_path / 'nothing'))
    assert missing.returncode == 2 and 'checkpoint.pt not found' in missing.stderr
    bogus = run('--policy', 'policies/sac_random_obstacles.npz', '--out', str(tmp_path),
                '--only', 'gravity')
    assert bogus.returncode == 2 and 'no perturbation' in bogus.stderr
    assert run('--policy', 'x.npz').returncode == 2           # no --out
