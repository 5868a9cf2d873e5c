"""make soak, short (45 s, 21 of them warm-up): simulator, agent, trainer and
recorder train together while memory, CPU, rates and transitions are sampled; the run
must hold the soak's criteria."""

import json

import pytest
from rosharness import RosProcess

pytestmark = [pytest.mark.ros, pytest.mark.alone]


def test_45_seconds_of_training_hold_the_soak_criteria(tmp_path):
    out = tmp_path / 'soak'
    soak = RosProcess('rl_nav_harness', 'soak', args=[
        '--minutes', '0.75', '--sample', '1.5', '--warmup-minutes', '0.35', '--out', str(out),
        '--split-mb', '4', '--checkpoint-every', '100'])
    code = soak.wait(timeout=400)
    report = json.loads((out / 'soak_report.json').read_text())
    assert report['criteria'] == {'rss_growth_after_warmup_below': True,
                                  'no_transition_lost': True, 'no_process_restarted': True,
                                  'every_bag_split_readable': True}, (
        report['criteria'], report['rss_growth_after_warmup'], report['events'],
        {k: report[k] for k in ('transitions_sent', 'transitions_received',
                                'sent_before_the_trainer_matched', 'sequence_gaps',
                                'trainer_lost', 'drain_waited_s')})
    assert code == 0, soak.output()[-3000:]
    assert len(report['samples']) >= 20
    # a volume, not a rate: enough transitions that loss would show (a fast session sends
    # over 5,000 in these 45 s, a slow one under 3,000; throughput is bench-scale's figure)
    assert report['transitions_sent'] > 1_000 and report['sequence_gaps'] == 0
    # counted after the agent stopped and the trainer's statistics caught up, against the
    # agent's own numbering: all of them. The agent starts once the trainer subscribes and
    # holds what it sends until its three readers (monitor, recorder, trainer) match, so
    # none was sent before the trainer's reader matched
    early = report['sent_before_the_trainer_matched']
    assert report['transitions_received'] >= report['transitions_sent']
    assert early == 0, early
    # a checkpoint every 100 updates: written in a slow session too (one of 2026-12-21
    # made 362 updates in these 45 s after the trainer's 2,000 learning_starts)
    assert report['checkpoint_writes'] >= 1 and report['gradient_steps'] > 100
    assert len(report['bag_splits']) >= 2                  # 4 MB splits: several
    assert all(s['messages'] > 0 for s in report['bag_splits'])
    assert set(report['rss_mb_final']) == {'sim', 'recorder', 'trainer', 'agent'}
    assert (out / 'rss.png').stat().st_size > 10_000
