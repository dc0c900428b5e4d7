#!/usr/bin/env bash
# The Python package's tests: a fresh virtual environment, `pip install
# ./python` (maturin builds the PyO3 extension from this checkout), pytest.
# Skips, saying why, only when no Python 3.9+ with venv and pip is there.
set -euo pipefail
cd "$(dirname "$0")/.."
python=""
for candidate in python3 python; do
  if command -v "$candidate" >/dev/null 2>&1 \
    && "$candidate" -c 'import sys, venv, ensurepip; sys.exit(sys.version_info < (3, 9))' 2>/dev/null; then
    python="$candidate"
    break
  fi
done
if [ -z "$python" ]; then
  echo "python test: SKIPPED: no Python 3.9+ with venv and pip on this machine"
  exit 0
fi
venv="$(mktemp -d -t vigil-venv.XXXXXX)"
trap 'rm -rf "$venv"' EXIT
"$python" -m venv "$venv"
"$venv/bin/python" -m pip install --quiet --upgrade pip
"$venv/bin/python" -m pip install --quiet './python[env]' pytest mcap 'tomli; python_version < "3.11"'
# The CLI the tests compare against: the release build cargo's tests made.
VIGIL_BIN="$(tests/release-bin.sh)" "$venv/bin/python" -m pytest python/tests -q
echo "python test: passed"
