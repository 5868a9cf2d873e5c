"""chaos.recovered without processes: when a restarted process counts as recovered."""

from types import SimpleNamespace

from rl_nav_harness.chaos import recovered

BEFORE = {'published': 5, 'restarts': 1, 'newest_split': 2, 'stamp': 9_000}


def watch(**kw):
    seen = dict(last_transition_t=20.0, stats_log=[(21.0, 0, 0, None)], published=(7, 19.0),
                acting_version=7, restarts=1, last_stamp_ns=12_000)
    seen.update(kw)
    return SimpleNamespace(**seen)


def test_a_trainer_recovers_once_it_reports_publishes_newer_weights_and_agents_use_them():
    assert recovered(watch(), 'trainer', BEFORE, 10.0, 2)
    assert not recovered(watch(published=(5, 19.0)), 'trainer', BEFORE, 10.0, 2)  # not newer
    assert not recovered(watch(published=(7, 9.0)), 'trainer', BEFORE, 10.0, 2)   # old news
    assert not recovered(watch(acting_version=6), 'trainer', BEFORE, 10.0, 2)
    assert not recovered(watch(stats_log=[(9.0, 0, 0, None)]), 'trainer', BEFORE, 10.0, 2)
    assert not recovered(watch(last_transition_t=9.0), 'trainer', BEFORE, 10.0, 2)


def test_an_agent_a_recorder_and_a_simulator_each_show_their_own_sign():
    # the agent: a new publisher (its sequences start again), acting with the latest policy
    assert recovered(watch(restarts=2), 'agent', BEFORE, 10.0, 2)
    assert not recovered(watch(), 'agent', BEFORE, 10.0, 2)
    assert not recovered(watch(restarts=2, acting_version=6), 'agent', BEFORE, 10.0, 2)
    # the recorder: a new split while transitions flow
    assert recovered(watch(), 'recorder', BEFORE, 10.0, 3)
    assert not recovered(watch(), 'recorder', BEFORE, 10.0, 2)
    # the simulator: its clock started again from 0
    assert recovered(watch(last_stamp_ns=300), 'sim', BEFORE, 10.0, 2)
    assert not recovered(watch(), 'sim', BEFORE, 10.0, 2)
    assert not recovered(watch(last_stamp_ns=300, last_transition_t=None), 'sim', BEFORE,
                         10.0, 2)
