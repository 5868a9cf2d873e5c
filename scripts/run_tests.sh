#!/usr/bin/env bash
# Run the test suite with DDS confined to this machine and a private domain per session.
#
#   scripts/run_tests.sh                 the whole suite (make test): the tests that start no
#                                        ROS process (not marked `ros`) on both cores with
#                                        pytest-xdist, then the `ros` tests one at a time (they
#                                        time real processes that share the two cores)
#   scripts/run_tests.sh ARGS...         plain pytest with ARGS, one process
set -o pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$ROOT"
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
# A private domain per session (1..100) unless the caller picked one; conftest.py checks it.
export ROS_DOMAIN_ID=${RL_NAV_TEST_DOMAIN_ID:-$(( ($$ % 100) + 1 ))}
export PYTHONDONTWRITEBYTECODE=1
if [ $# -gt 0 ]; then
  exec python -m pytest "$@"
fi
python -m pytest -m 'not ros' -n 2
unit=$?
python -m pytest -m ros
ros=$?
echo "run_tests: tests without ROS processes exit $unit, ROS tests exit $ros"
[ $unit -eq 0 ] && [ $ros -eq 0 ]
