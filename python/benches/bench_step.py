"""Simulation.step() from Python against the Rust loop, at N = 1,000.

    python benches/bench_step.py [--steps K] [--repeats R] [--plant physics|kinematic]

Times K calls of `sim.step()` (one boundary crossing per step) and one call
of `sim.run(K)` (the Rust loop, no crossing per step) over the same K steps
of worlds/swarm-1000.toml (1,000 agents), each from a freshly built
simulation, best of R interleaved repeats (time.perf_counter). Also times
`sim.step(sim.law_commands())`, the round trip a Python controller makes
(the law's (N, 2) array out, the commands back in). Prints the ratios; the
goal (issue 16) is step() ≤ 1.2× the Rust step.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

import vigil

WORLD = Path(__file__).resolve().parents[2] / "worlds" / "swarm-1000.toml"


def main() -> None:
    p = argparse.ArgumentParser(description="Simulation.step() against Simulation.run(k) at N = 1000")
    p.add_argument("--steps", type=int, default=250, help="steps per timing [250]")
    p.add_argument("--repeats", type=int, default=7, help="repeats, best taken [7]")
    p.add_argument("--plant", default="physics", choices=["physics", "kinematic"])
    args = p.parse_args()
    k = args.steps

    world = vigil.World.load(str(WORLD))

    def fresh():
        return vigil.Simulation(world, plant=args.plant)

    def time_rust():
        sim = fresh()
        t0 = time.perf_counter()
        sim.run(k)
        return time.perf_counter() - t0

    def time_step():
        sim = fresh()
        step = sim.step
        t0 = time.perf_counter()
        for _ in range(k):
            step()
        return time.perf_counter() - t0

    def time_commands():
        sim = fresh()
        t0 = time.perf_counter()
        for _ in range(k):
            sim.step(sim.law_commands())
        return time.perf_counter() - t0

    # the same steps give the same state either way
    a, b = fresh(), fresh()
    a.run(20)
    for _ in range(20):
        b.step()
    assert np.array_equal(a.state()["x"], b.state()["x"]), "step() and run() disagree"

    time_rust()  # warm-up
    labels = ("Simulation.run(k) (Rust loop)", "Simulation.step() × k", "Simulation.step(law_commands()) × k")
    funcs = (time_rust, time_step, time_commands)
    # interleaved, so that a change in the machine's load hits all three alike
    samples = [[] for _ in funcs]
    for _ in range(args.repeats):
        for s, f in zip(samples, funcs):
            s.append(f())
    rows = [(label, min(s), s) for label, s in zip(labels, samples)]

    n = len(fresh())
    rust = rows[0][1]
    print(f"{WORLD.name}: N = {n}, {args.plant} plant, {k} steps per timing, best of {args.repeats}")
    for label, t, all_t in rows:
        spread = f"{min(all_t) / k * 1e6:.0f}–{max(all_t) / k * 1e6:.0f}"
        print(f"  {label:38s} {t / k * 1e6:8.1f} µs/step  (range {spread} µs)  {t / rust:5.3f}× the Rust loop")
    ratio = rows[1][1] / rust
    verdict = "within" if ratio <= 1.2 else "ABOVE"
    print(f"step() / Rust step = {ratio:.3f}× ({verdict} the issue's 1.2× goal)")


if __name__ == "__main__":
    main()
