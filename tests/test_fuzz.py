"""make fuzz, short: every hostile case of rl_nav_harness/fuzz/cases.py sent three times to
the real nodes (agent, trainer, planner, viz, recorder under a fake simulator; sim_node for its own
inputs). Each node must survive, log why, and go on with the next valid message; nothing
non-finite may reach the commands or the learner; memory must stay bounded."""

import json

import pytest
from rosharness import RosProcess

from rl_nav_harness.fuzz.cases import CASES

pytestmark = [pytest.mark.ros, pytest.mark.alone]


def test_every_node_survives_logs_and_goes_on_after_hostile_input(tmp_path):
    out = tmp_path / 'fuzz'
    fuzz = RosProcess('rl_nav_harness', 'fuzz', args=[
        '--out', str(out), '--repeat', '3', '--warmup', '100', '--after', '8'])
    code = fuzz.wait(timeout=600)
    report = json.loads((out / 'fuzz_report.json').read_text())
    failed = [(row['case'], row['logged'], row['goes_on'], row['dead'])
              for row in report['cases'] if not row['passed']]
    assert failed == [], failed
    assert [row['case'] for row in report['cases']] == [c.name for c in CASES]
    assert report['nonfinite_commands'] == 0 and report['agent_commands'] > 100
    assert report['trainer_checkpoint_finite'] and report['rss_bounded'], report
    assert code == 0, fuzz.output()[-3000:]
    table = fuzz.output()
    assert '| `scan_million_beams` | `scan` |' in table and '**no**' not in table
