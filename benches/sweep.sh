#!/usr/bin/env bash
# Sweep throughput on this machine: a 200-run study of short worlds with
# --jobs 1 and --jobs 2 (the ratio is the parallel speed-up), and the
# per-run overhead of a sweep (world build, summary, synced journal line,
# outputs) against a 6-agent, 120 s run's simulation time.
#   benches/sweep.sh            (builds the release binary first)
set -euo pipefail
cd "$(dirname "$0")/.."
vigil="$(tests/release-bin.sh)"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

now() { date +%s.%N; }

# 200 runs of ring-paper: on the physics plant for 20 s, on the kinematic
# plant for 60 s (about the same time per run).
for plant in physics kinematic; do
  duration=20.0; [ "$plant" = kinematic ] && duration=60.0
  cat > "$work/short-$plant.toml" <<TOML
base = "$PWD/worlds/ring-paper.toml"
plant = "$plant"
seeds = 200
[[axis]]
key = "world.duration"
values = [$duration]
[[axis]]
key = "world.settle_time"
values = [10.0]
TOML
  # Three rounds, the median ratio: the wall clock of a VM is noisy.
  : > "$work/rounds-$plant"
  for round in 1 2 3; do
    rm -rf "$work/j1" "$work/j2"
    t0=$(now); "$vigil" sweep "$work/short-$plant.toml" --out "$work/j1" --jobs 1 --quiet; t1=$(now)
    "$vigil" sweep "$work/short-$plant.toml" --out "$work/j2" --jobs 2 --quiet; t2=$(now)
    cmp -s "$work/j1/runs.csv" "$work/j2/runs.csv" || { echo "runs.csv differs between --jobs 1 and 2" >&2; exit 1; }
    echo "$t0 $t1 $t2" >> "$work/rounds-$plant"
  done
  python3 - "$work/rounds-$plant" "$plant" "$duration" <<'PY'
import sys, statistics
rounds = [list(map(float, l.split())) for l in open(sys.argv[1])]
one = [b - a for a, b, c in rounds]
two = [c - b for a, b, c in rounds]
ratios = [o / t for o, t in zip(one, two)]
print(f"200 runs of ring-paper, {sys.argv[2]} plant, {float(sys.argv[3]):.0f} s each, 3 rounds: "
      f"--jobs 1 {statistics.median(one):.2f} s, --jobs 2 {statistics.median(two):.2f} s (median); "
      f"speed-up {statistics.median(ratios):.2f}x (rounds: {', '.join(f'{r:.2f}' for r in ratios)})")
PY
done

# The per-run overhead: each run's wall clock in its worker (world built
# from the study, simulation, summary) beyond its simulation, from
# timing.csv; the journal line is written and synced by another thread.
cat > "$work/long.toml" <<TOML
base = "$PWD/worlds/ring-paper.toml"
seeds = 10
TOML
"$vigil" sweep "$work/long.toml" --out "$work/long" --jobs 1 --quiet
python3 - "$work/long/timing.csv" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
wall = sum(float(r["wall_s"]) for r in rows) / len(rows)
sim = sum(float(r["sim_s"]) for r in rows) / len(rows)
print(f"ring-paper runs (6 agents, 120 s): {1000 * sim:.1f} ms simulating, {1000 * (wall - sim):.3f} ms more "
      f"per run in the sweep: overhead {100 * (wall - sim) / sim:.2f} %")
PY
