#!/usr/bin/env bash
# Headless Chromium for the page tests (the run report) and the README screenshots:
# Debian's package, installed with apt when it is missing. Idempotent.
set -euo pipefail
if command -v chromium >/dev/null 2>&1 || [[ -n "${RL_NAV_CHROMIUM:-}" ]]; then
  exit 0
fi
if [[ $(id -u) -ne 0 ]] || ! command -v apt-get >/dev/null 2>&1; then
  echo "setup: Chromium is missing and cannot be installed here (needs root and apt)." \
       "Install Debian's 'chromium' package or set RL_NAV_CHROMIUM=/path/to/chrome;" \
       "the report page tests need it." >&2
  exit 0
fi
echo "setup: installing Debian's chromium (headless page tests)"
apt-get update -qq
DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null
