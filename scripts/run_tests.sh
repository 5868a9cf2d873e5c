#!/usr/bin/env bash
# Run the test suite with DDS confined to this machine and a private domain per session.
set -eo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$ROOT"
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
# A private domain per session (1..100) unless the caller picked one; conftest.py checks it.
export ROS_DOMAIN_ID=${RL_NAV_TEST_DOMAIN_ID:-$(( ($$ % 100) + 1 ))}
export PYTHONDONTWRITEBYTECODE=1
exec python -m pytest "$@"
