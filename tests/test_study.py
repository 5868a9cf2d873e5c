"""make study, tiny: the search (stored, resumed), the runs of every variant, the table, the
plots, and tuned parameters that trainer_node loads with --params-file."""

import json

import pytest
import yaml
from rosharness import RosProcess, wait_for

from rl_nav_agent.nodes.trainer_params import PARAMS
from rl_nav_common.param_table import check_values, defaults

pytestmark = [pytest.mark.ros, pytest.mark.alone]


def test_tiny_study_tunes_runs_every_variant_and_writes_loadable_parameters(tmp_path):
    out = tmp_path / 'study'
    study = RosProcess('rl_nav_tools', 'study', args=['--preset', 'tiny', '--out', str(out)])
    assert study.wait(timeout=400) == 0, study.output()[-3000:]
    result = json.loads((out / 'study.json').read_text())
    names = [r['variant'] for r in result['rows']]
    assert names == ['sac (dense)', 'sac+her (dense)', 'ppo (dense)']
    for row in result['rows']:
        assert row['seeds'] == 1 and 0.0 <= row['success_mean'] <= 1.0
        curve = result['curves'][row['variant']][0]
        assert [p['steps'] for p in curve] == [600, 1200]        # two evaluations
    assert all(s['trials'] == 2 for s in result['searches'])
    table = (out / 'study.md').read_text()
    assert table.count('\n| ') == 1 + 3 + 1 + 2 and 'tuned/sac.yaml' in table
    assert '95 % interval' in table and '## Sensitivity' in table
    for search, row in zip(result['searches'], result['sensitivity']):
        finals = [t['success'] for t in search['trial_results'] if t['state'] == 'COMPLETE']
        assert len(search['trial_results']) == 2 and row['finals'] == finals
        assert all(0.0 <= f <= 1.0 for f in finals)
    assert (out / 'sensitivity.png').stat().st_size > 5_000
    for algorithm in ('sac', 'ppo'):
        assert (out / f'curves_{algorithm}.png').stat().st_size > 5_000
        values = yaml.safe_load((out / 'tuned' / f'{algorithm}.yaml').read_text())
        tuned = values['/**']['ros__parameters']
        assert tuned['algorithm'] == algorithm and 'learning_rate' in tuned
        check_values({**defaults(PARAMS), **tuned}, PARAMS)
    # the node itself loads the file
    trainer = RosProcess('rl_nav_agent', 'trainer_node', ros_args=[
        '--params-file', str(out / 'tuned' / 'ppo.yaml'), '-p', f"run_dir:={tmp_path / 'run'}"])
    wait_for(lambda: 'ppo trainer' in trainer.output(), 30.0, message='the tuned trainer')
    assert trainer.stop() == 0
    # running again resumes the stored searches (no trial is redone) and keeps the
    # finished runs, one file each
    assert sorted(p.name for p in (out / 'runs').iterdir()) == [
        'ppo_dense_s0.json', 'sac_dense_s0.json', 'sac_her_dense_s0.json']
    again = RosProcess('rl_nav_tools', 'study', args=[
        '--preset', 'tiny', '--out', str(out), '--algorithms', 'sac'])
    assert again.wait(timeout=400) == 0, again.output()[-3000:]
    resumed = json.loads((out / 'study.json').read_text())
    assert resumed['searches'][0]['algorithm'] == 'sac' and \
        resumed['searches'][0]['trials'] == 2
    assert again.output().count('kept in') == 2
    for name in ('sac (dense)', 'sac+her (dense)'):
        assert resumed['curves'][name] == result['curves'][name]
    # a kept run of other settings is refused, naming the file, before anything runs
    cell = json.loads((out / 'runs' / 'sac_dense_s0.json').read_text())
    cell['settings']['steps'] = 999
    (out / 'runs' / 'sac_dense_s0.json').write_text(json.dumps(cell))
    clash = RosProcess('rl_nav_tools', 'study', args=[
        '--preset', 'tiny', '--out', str(out), '--algorithms', 'sac'])
    assert clash.wait(timeout=400) != 0
    assert 'sac_dense_s0.json holds a run of settings' in clash.output()
    # the searches alone (their sensitivity and tuned files), resumed, without a run
    only = RosProcess('rl_nav_tools', 'study', args=[
        '--preset', 'tiny', '--out', str(out), '--searches-only'])
    assert only.wait(timeout=400) == 0, only.output()[-3000:]
    assert 'seed 0: final success' not in only.output()          # no run
    searched = json.loads((out / 'searches.json').read_text())
    assert [s['algorithm'] for s in searched['searches']] == ['sac', 'ppo']
    assert all(s['trials'] == 2 for s in searched['searches'])
    assert '## Sensitivity' in (out / 'searches.md').read_text()
