#!/usr/bin/env bash
# Fuzz the world loader for a bounded time: mutated copies of the shipped
# worlds must load or be refused with a located error, never panic or hang,
# and every world `check` accepts must build a plant.
#   tests/fuzz-worlds.sh [SECONDS] [SEED]     (default 60 s, seed 1)
set -euo pipefail
cd "$(dirname "$0")/.."
VIGIL_FUZZ_SECONDS="${1:-60}" VIGIL_FUZZ_SEED="${2:-1}" \
  cargo test --release --test fuzz_worlds -- --nocapture
