#!/usr/bin/env bash
# Builds the release `vigil` binary and prints its path, wherever cargo puts
# its build folder (CARGO_TARGET_DIR, a config's build.target-dir, or
# ./target): the scripts of ./test.sh run that binary, never a stale one
# under the checkout.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet --bin vigil
dir="$(cargo metadata --format-version 1 --no-deps | sed -n 's/.*"target_directory":"\([^"]*\)".*/\1/p')"
[ -n "$dir" ] || { echo "release-bin: cargo metadata gave no target_directory" >&2; exit 1; }
bin="$dir/release/vigil"
[ -x "$bin" ] || { echo "release-bin: no binary at $bin" >&2; exit 1; }
echo "$bin"
