"""The conformance suite is not a rubber stamp: run against a simulator broken on purpose
(tests/conformance/broken_sim.py), exactly the checks for its faults fail."""

import os
import pathlib
import subprocess
import sys
import xml.etree.ElementTree as ET

import pytest

pytestmark = [pytest.mark.ros, pytest.mark.alone]

ROOT = pathlib.Path(__file__).resolve().parents[1]


def run_suite(tmp_path, faults: str, sync: str = '') -> dict:
    """{test name: 'passed' | 'failed' | 'skipped'} of the suite against broken_sim."""
    report = tmp_path / f'{faults}.xml'
    env = dict(os.environ)
    env['RL_NAV_CONFORMANCE_SIM'] = (f'{sys.executable} {ROOT}/tests/conformance/broken_sim.py '
                                     f'{faults} --ros-args -p lockstep_timeout:=0.1')
    env['RL_NAV_CONFORMANCE_REQUIRE'] = 'reset'
    env['RL_NAV_CONFORMANCE_SYNC'] = sync
    env['ROS_DOMAIN_ID'] = str((int(os.environ['ROS_DOMAIN_ID']) + 49) % 100 + 1)  # another
    subprocess.run([sys.executable, '-m', 'pytest', '-q', '-p', 'no:cacheprovider',
                    f'--junitxml={report}', 'tests/conformance/test_contract.py'],
                   cwd=ROOT, env=env, capture_output=True, timeout=600)
    out = {}
    for case in ET.parse(report).getroot().iter('testcase'):
        name = case.get('name').split('[')[0]
        kinds = {child.tag for child in case}
        out[name] = ('failed' if kinds & {'failure', 'error'} else
                     'skipped' if 'skipped' in kinds else 'passed')
    return out


def test_suite_fails_a_simulator_that_lies_about_range_ignores_silence_and_tunnels(tmp_path):
    result = run_suite(tmp_path, 'range_lie,no_watchdog,tunnels')
    failed = {k for k, v in result.items() if v == 'failed'}
    assert failed == {'test_scans_and_odometry_are_well_formed',
                      'test_commands_that_stop_arriving_stop_the_robot',
                      'test_the_robot_cannot_drive_through_a_wall'}, result
    assert result['test_reset_is_deterministic_per_seed_and_refuses_bad_requests'] == 'passed'
    assert result['test_contact_messages_pair_with_scans'] == 'skipped'   # not offered


def test_suite_fails_a_simulator_with_clockwise_yaw(tmp_path):
    result = run_suite(tmp_path, 'yaw_flipped')
    assert result[
        'test_positive_angular_command_turns_counter_clockwise_and_the_scan_turns_with_it'] \
        == 'failed', result
    for name in ('test_required_topics_have_the_contract_types',
                 'test_scans_and_odometry_are_well_formed',
                 'test_each_step_has_one_stamp_and_time_moves_forward',
                 'test_stops_cleanly_on_sigint'):
        assert result[name] == 'passed', result


def test_suite_passes_odometry_of_other_stamps_when_checking_for_sync_latest(tmp_path):
    """odom stamped 3 ms before its scan breaks the one-stamp rule, not sync:=latest."""
    result = run_suite(tmp_path, 'odom_offset', sync='latest')
    assert {v for k, v in result.items() if k != 'test_contact_messages_pair_with_scans'} \
        == {'passed'}, result
