#!/usr/bin/env bash
# Whole `vigil run` processes at N = 10 … 100,000 agents on both plants:
# agent-steps per second as summary.json measures them (the run's
# simulation, every metric on, no outputs written), the median of three.
# The worlds are made here: N agents in concentric rings of 100 slots
# 0.6 m apart around two virtual leaders on a line (swarm-1000's layout,
# larger), each agent starting within 5 cm of its slot, 1,000 steps of
# 0.02 s (N = 10,000: 250; N = 100,000: 100).
#   benches/scaling.sh [N ...]          (builds the release binary first)
# Prints one table row per N: kinematic and physics agent-steps/s.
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

rate() { # WORLD PLANT
  for _ in 1 2 3; do
    "$vigil" run "$1" --plant "$2" --json --quiet 2>/dev/null \
      | python3 -c "import json,sys; print(json.load(sys.stdin)['agent_steps_per_s'])" || echo nan
  done | sort -g | sed -n 2p
}

printf '| N | kinematic (agent-steps/s) | physics (agent-steps/s) |\n| --- | --- | --- |\n'
for n in "${sizes[@]}"; do
  world "$n" "$work/n$n.toml"
  k="$(rate "$work/n$n.toml" kinematic)"
  p="$(rate "$work/n$n.toml" physics)"
  printf '| %s | %.2f M | %.2f M |\n' "$n" "$(python3 -c "print($k/1e6)")" "$(python3 -c "print($p/1e6)")"
done
