#!/usr/bin/env bash
# Every test the project has, in one command: cargo's tests (release: debug
# Rapier is ~60x slower), then the Slurm job-array test (tests/slurm.sh),
# which installs Slurm from Debian's packages when it is missing and skips,
# saying why, only where it cannot be installed or started, then the Python
# package's pytest suite in a fresh virtual environment (tests/python.sh),
# then replay.html in headless Chromium (tests/browser.sh), which installs
# Chromium and playwright-core when missing and skips, saying why, only
# where they cannot be installed.
set -euo pipefail
cd "$(dirname "$0")"
cargo test --release
tests/slurm.sh
tests/python.sh
tests/browser.sh
