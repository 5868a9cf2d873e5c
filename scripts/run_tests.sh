#!/usr/bin/env bash
# Run the test suite with DDS confined to this machine and a private domain per session.
#
#   scripts/run_tests.sh                 the whole suite (make test): the tests that start no
#                                        ROS process (not marked `ros`) on both cores with
#                                        pytest-xdist; then the `ros` tests that mostly wait
#                                        on DDS, two at a time (a file per worker, each worker
#                                        on a domain of its own: conftest.py); then the ones
#                                        marked `alone` one at a time (they time CPU-bound
#                                        training or run in real time on the two cores)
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
python -m pytest -m 'ros and not alone' -n 2 --dist loadfile
ros=$?
python -m pytest -m 'ros and alone'
alone=$?
echo "run_tests: tests without ROS processes exit $unit, ROS tests exit $ros," \
  "ROS tests run alone exit $alone"
[ $unit -eq 0 ] && [ $ros -eq 0 ] && [ $alone -eq 0 ]
