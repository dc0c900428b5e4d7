"""vigil.env's speed through Python (issue 27).

    python benches/bench_env.py [--repeats R]

1. ``VectorEnv``: M = 64 copies of the 6-agent hexagon (worlds/hexagon.toml)
   on the kinematic plant, random actions, K steps per timing: agent-steps
   per second through Python (M·N·K over the wall-clock of the ``step``
   calls). The goal: ≥ 1 M agent-steps/s on a 2-core machine.
2. ``SurveillanceEnv.step()`` at N = 1,000 (worlds/swarm-1000.toml) against
   the Rust step of the same world (``Simulation.run(k)``), both plants;
   the goal: ≤ 1.3×.

Best of R interleaved repeats (time.perf_counter).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

import vigil
from vigil.env import SurveillanceEnv, VectorEnv

WORLDS = Path(__file__).resolve().parents[2] / "worlds"


def vector(repeats: int, copies: int = 64, steps: int = 200) -> float:
    world = vigil.World.load(str(WORLDS / "hexagon.toml"))
    env = VectorEnv(world, copies=copies)
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, size=(steps, copies, world.agents, 2))
    best = float("inf")
    for r in range(repeats):
        env.reset(seed=r)
        t = time.perf_counter()
        for k in range(steps):
            env.step(actions[k])
        best = min(best, time.perf_counter() - t)
    return copies * world.agents * steps / best


def parallel(repeats: int, plant: str, steps: int = 50) -> tuple[float, float]:
    world = vigil.World.load(str(WORLDS / "swarm-1000.toml"))
    env = SurveillanceEnv(world, plant=plant)
    best_env = best_rust = float("inf")
    for r in range(repeats):
        env.reset(seed=1000)
        actions = {a: np.array([0.1, 0.0], np.float32) for a in env.possible_agents}
        t = time.perf_counter()
        for _ in range(steps):
            env.step(actions)
        best_env = min(best_env, (time.perf_counter() - t) / steps)
        sim = vigil.Simulation(world, plant)
        t = time.perf_counter()
        sim.run(steps)
        best_rust = min(best_rust, (time.perf_counter() - t) / steps)
    return best_env, best_rust


def main() -> None:
    p = argparse.ArgumentParser(description="vigil.env's speed")
    p.add_argument("--repeats", type=int, default=5)
    args = p.parse_args()
    rate = vector(args.repeats)
    print(f"VectorEnv, 64 copies of hexagon (6 agents), kinematic: {rate / 1e6:.2f} M agent-steps/s")
    for plant in ["kinematic", "physics"]:
        env, rust = parallel(args.repeats, plant)
        print(
            f"SurveillanceEnv.step() at N = 1000, {plant}: {env * 1e3:.2f} ms against the Rust step's "
            f"{rust * 1e3:.2f} ms ({env / rust:.2f}×)"
        )


if __name__ == "__main__":
    main()
