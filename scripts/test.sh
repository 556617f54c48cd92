#!/usr/bin/env bash
# The README's test command: installs everything the tests need, then runs the whole suite
# (numeric core, dashboard unit tests and browser tests in headless Chromium).
#   - Debian's chromium, chromium-driver and nodejs, when missing (apt-get; root or sudo)
#   - a virtual environment .venv with requirements-dev.txt (pinned runtime + test tools)
# Extra arguments go to pytest, e.g.  bash scripts/test.sh -k criterion
set -euo pipefail
cd "$(dirname "$0")/.."

PKGS=""
command -v chromium >/dev/null 2>&1 || PKGS="$PKGS chromium"
command -v chromedriver >/dev/null 2>&1 || PKGS="$PKGS chromium-driver"
command -v node >/dev/null 2>&1 || PKGS="$PKGS nodejs"     # runs the composed clientside JS
if [ -n "$PKGS" ]; then
  echo "== installing Debian's$PKGS for the browser and clientside tests"
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq $PKGS >/dev/null
fi

PY="${PYTHON:-python3}"
if [ ! -x .venv/bin/python ]; then
  echo "== creating .venv"
  "$PY" -m venv .venv
fi
echo "== installing requirements-dev.txt into .venv"
.venv/bin/python -m pip install -q --disable-pip-version-check -r requirements-dev.txt

echo "== running the test suite"
exec .venv/bin/python -m pytest "$@"
