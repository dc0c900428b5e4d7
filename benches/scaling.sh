#!/usr/bin/env bash
# Whole `vigil run` processes at N = 10 … 100,000 agents on both plants,
# on one thread and on two (`--threads`): agent-steps per second as
# summary.json measures them (the run's simulation, every metric on, no
# outputs written), the median of three; beside them navground's own loop
# (benches/navground_peer.py, N ≤ 10,000) when the Python package is
# importable by $PYTHON (default python3).
# The worlds are made here: N agents in concentric rings of 100 slots
# 0.6 m apart around two virtual leaders on a line (swarm-1000's layout,
# larger), each agent starting within 5 cm of its slot, 1,000 steps of
# 0.02 s (N = 10,000: 250; N = 100,000: 100).
#   benches/scaling.sh [N ...]          (builds the release binary first)
# Prints one table row per N: agent-steps/s of each plant on 1 and 2 threads,
# and navground's.
set -euo pipefail
cd "$(dirname "$0")/.."
vigil="$(tests/release-bin.sh)"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
sizes=("$@")
[ ${#sizes[@]} -eq 0 ] && sizes=(10 100 1000 10000 100000)

world() { # N FILE
  python3 - "$1" "$2" <<'PY'
import math, random, sys
n, path = int(sys.argv[1]), sys.argv[2]
random.seed(n)
per = min(n, 100)
steps = 100 if n >= 100000 else (250 if n >= 10000 else 1000)
lines = ["[world]", f'name = "scaling, {n} agents"', f"duration = {steps * 0.02:.2f}", "dt = 0.02",
         "seed = 1", f"settle_time = {steps * 0.01:.2f}", f"record_every = {steps}", "",
         "[agent]", "radius = 0.2", "mass = 1.0", "speed_min = 0.3", "speed_max = 3.0", "accel_max = 3.0",
         "turn_rate_max_deg_s = 180.0", 'no_slip = "ideal"', "", "[formation]", 'leader = "path"', "b1 = 2.0",
         "slots = ["]
poses = []
for i in range(n):
    ring, k = divmod(i, per)
    d = max(10.0, 0.4 * per / math.pi) + 0.6 * ring
    a = 360.0 * k / per + (180.0 / per if ring % 2 else 0.0)
    lines.append(f"  {{ d = {d:.3f}, alpha_deg = {a:.3f} }},")
    t = math.radians(a)
    poses.append(f"  {{ x = {d * math.cos(t) + random.uniform(-0.05, 0.05):.3f}, "
                 f"y = {d * math.sin(t) + random.uniform(-0.05, 0.05):.3f}, heading_deg = {a + 90:.1f}, speed = 1.0 }},")
lines += ["]", "", "[formation.path]", 'kind = "line"', "start = [0.0, 0.0]", "velocity = [1.0, 0.0]", "",
          "[initial]", "poses = ["] + poses + ["]"]
open(path, "w").write("\n".join(lines) + "\n")
PY
}

rate() { # WORLD PLANT THREADS
  for _ in 1 2 3; do
    "$vigil" run "$1" --plant "$2" --threads "$3" --json --quiet 2>/dev/null \
      | python3 -c "import json,sys; print(json.load(sys.stdin)['agent_steps_per_s'])" || echo nan
  done | sort -g | sed -n 2p
}

python="${PYTHON:-python3}"
navground() { # N
  if [ "$1" -gt 10000 ] || ! "$python" -c "import navground" 2>/dev/null; then echo "—"; return; fi
  "$python" benches/navground_peer.py --agents "$1" --json --budget 10 \
    | "$python" -c "import json,sys; print('%.2f M' % (json.load(sys.stdin)['results'][0]['agent_steps_per_s'] / 1e6))"
}

mega() { python3 -c "print('%.2f M' % ($1 / 1e6))"; }

printf '| N | kinematic, 1 thread | kinematic, 2 threads | physics, 1 thread | physics, 2 threads | navground |\n'
printf '| --- | --- | --- | --- | --- | --- |\n'
for n in "${sizes[@]}"; do
  world "$n" "$work/n$n.toml"
  k1="$(rate "$work/n$n.toml" kinematic 1)"
  k2="$(rate "$work/n$n.toml" kinematic 2)"
  p1="$(rate "$work/n$n.toml" physics 1)"
  p2="$(rate "$work/n$n.toml" physics 2)"
  printf '| %s | %s | %s | %s | %s | %s |\n' "$n" "$(mega "$k1")" "$(mega "$k2")" "$(mega "$p1")" "$(mega "$p2")" "$(navground "$n")"
done
