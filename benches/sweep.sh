#!/usr/bin/env bash
# Sweep throughput on this machine: a 200-run study of short worlds with
# --jobs 1 and --jobs 2 (the ratio is the parallel speed-up), and the
# per-run overhead of a sweep (world build, summary, synced journal line,
# outputs) against a 6-agent, 120 s run's simulation time.
#   benches/sweep.sh            (builds the release binary first)
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q
vigil="$PWD/target/release/vigil"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

now() { date +%s.%N; }

cat > "$work/short.toml" <<TOML
base = "$PWD/worlds/ring-paper.toml"
seeds = 200
[[axis]]
key = "world.duration"
values = [20.0]
[[axis]]
key = "world.settle_time"
values = [10.0]
TOML
t0=$(now); "$vigil" sweep "$work/short.toml" --out "$work/j1" --jobs 1 --quiet; t1=$(now)
"$vigil" sweep "$work/short.toml" --out "$work/j2" --jobs 2 --quiet; t2=$(now)
cmp -s "$work/j1/runs.csv" "$work/j2/runs.csv" || { echo "runs.csv differs between --jobs 1 and 2" >&2; exit 1; }
python3 - "$t0" "$t1" "$t2" <<'PY'
import sys
t0, t1, t2 = map(float, sys.argv[1:])
one, two = t1 - t0, t2 - t1
print(f"200 runs of ring-paper for 20 s: --jobs 1 {one:.2f} s, --jobs 2 {two:.2f} s, speed-up {one / two:.2f}x")
PY

# The per-run overhead: the cost of 20 more runs beyond their simulation
# time (the sweep's fixed costs, start-up and the five output files, cancel).
for n in 10 30; do
  cat > "$work/long-$n.toml" <<TOML
base = "$PWD/worlds/ring-paper.toml"
seeds = $n
TOML
  t0=$(now); "$vigil" sweep "$work/long-$n.toml" --out "$work/long-$n" --jobs 1 --quiet; t1=$(now)
  echo "$t0 $t1" > "$work/long-$n.time"
done
python3 - "$work" <<'PY'
import csv, sys
work = sys.argv[1]
def measure(n):
    t0, t1 = map(float, open(f"{work}/long-{n}.time").read().split())
    sim = sum(float(r["sim_s"]) for r in csv.DictReader(open(f"{work}/long-{n}/timing.csv")))
    return t1 - t0, sim
(t10, s10), (t30, s30) = measure(10), measure(30)
extra, sim = t30 - t10, s30 - s10
print(f"ring-paper runs (6 agents, 120 s), --jobs 1: {1000 * sim / 20:.1f} ms simulating a run, "
      f"{1000 * (extra - sim) / 20:.2f} ms more per run in the sweep: overhead {100 * (extra - sim) / sim:.1f} %")
PY
