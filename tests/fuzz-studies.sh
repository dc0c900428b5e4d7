#!/usr/bin/env bash
# Fuzz studies for a bounded time: mutated study files given to `vigil check`
# and `vigil sweep`, damaged shard folders given to `vigil sweep merge`, must
# exit 0, 1 or 2, never panic or hang.
#   tests/fuzz-studies.sh [SECONDS] [SEED]     (default 60 s, seed 1)
set -euo pipefail
cd "$(dirname "$0")/.."
VIGIL_FUZZ_SECONDS="${1:-60}" VIGIL_FUZZ_SEED="${2:-1}" \
  cargo test --release --test fuzz_studies -- --nocapture
