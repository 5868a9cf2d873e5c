"""The fuzzer's evidence (rl_nav_harness/fuzz/harness.py): a case's log lines are the
nodes' complaints about it, never what the fuzzer's own publishers set off."""

from rl_nav_harness.fuzz.harness import LogTail


def test_the_fuzzers_own_second_trainer_warning_is_never_a_cases_evidence(tmp_path):
    log = tmp_path / 'trainer.log'
    log.write_text('[INFO] [1.0] [trainer]: started\n')
    tail = LogTail(log)
    tail.mark()
    with open(log, 'a') as f:
        f.write("[WARN] [2.0] [trainer]: 1 other publisher(s) of policy_weights on ROS domain "
                "7: another trainer is running.\n")
    assert tail.new_complaints() == []
    with open(log, 'a') as f:
        f.write('[WARN] [3.0] [trainer]: dropped a TransitionBatch of 9000000 bytes unread\n')
    assert tail.new_complaints() == ['[WARN] [3.0] [trainer]: dropped a TransitionBatch of '
                                     '9000000 bytes unread']
