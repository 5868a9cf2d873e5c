"""make chaos, short (one round): each of simulator, agent, trainer and recorder is killed
once during training and restarted as a supervisor would; every cycle must recover with
the chaos tool's criteria."""

import json

import pytest
from rosharness import RosProcess

from rl_nav_agent.training.checkpoint import load_checkpoint

pytestmark = [pytest.mark.ros, pytest.mark.alone]


def test_one_round_of_kills_recovers_every_process(tmp_path):
    out = tmp_path / 'chaos'
    chaos = RosProcess('rl_nav_harness', 'chaos', args=[
        '--cycles', '4', '--min-gap', '4', '--max-gap', '6', '--checkpoint-every', '300',
        '--split-mb', '4', '--out', str(out), '--seed', '0'])
    code = chaos.wait(timeout=500)
    report = json.loads((out / 'chaos_report.json').read_text())
    assert all(report['criteria'].values()), (report['criteria'], report['cycles'],
                                              chaos.output()[-3000:])
    assert code == 0
    kills = {(c['process'], c['signal']) for c in report['cycles']}
    # seed 0 draws the torn cases: a trainer and a recorder killed outright
    assert kills == {('recorder', 'SIGKILL'), ('agent', 'SIGTERM'), ('trainer', 'SIGKILL'),
                     ('sim', 'SIGTERM')}
    for c in report['cycles']:
        assert c['recovered'] and 0 < c['recovery_s'] < 90, c
        assert c['lost'] is not None and c['lost'] <= c['lost_bound'], c
    trainer = next(c for c in report['cycles'] if c['process'] == 'trainer')
    assert trainer['checkpoint']['loads'] and trainer['exit_code'] == -9
    assert trainer['resumed_gradient_steps'] >= trainer['checkpoint']['updates'] > 0
    assert trainer['resumed_policy_version'] > trainer['checkpoint']['version']
    recorder = next(c for c in report['cycles'] if c['process'] == 'recorder')
    assert recorder['finished_splits_readable'] and recorder['cut_short']
    # the split the SIGKILL cut short was set aside by the restarted recorder, by name
    assert report['set_aside_splits'] == [recorder['cut_short'][0] + '.unfinished']
    readable = [s for s in report['bag_splits'] if s['readable']]
    assert len(readable) >= 2 and all(s['messages'] > 0 for s in readable)
    assert report['sequence_gaps'] == 0 and report['publisher_restarts'] >= 1
    assert report['trainer']['gradient_steps'] > trainer['resumed_gradient_steps']
    assert load_checkpoint(out / 'trainer' / 'checkpoint.pt')['format']
    table = (out / 'chaos_report.md').read_text()
    assert table.count('\n| ') >= 4 + len(report['criteria'])
