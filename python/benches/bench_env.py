"""vigil.env's speed through Python (issue 27).

    python benches/bench_env.py [--repeats R]

1. ``VectorEnv``: M = 64 copies of the 6-agent hexagon (worlds/hexagon.toml)
   on the kinematic plant, random actions, K steps per timing: agent-steps
   per second through Python (M·N·K over the wall-clock of the ``step``
   calls). The goal: ≥ 1 M agent-steps/s on a 2-core machine.
2. ``SurveillanceEnv.step()`` at N = 1,000 (worlds/swarm-1000.toml) against
   the Rust step of the same world (``Simulation.run(k)``), both plants;
   the goal: ≤ 1.3×.

Best of R interleaved repeats (time.perf_counter). With ``--figure
FILE.svg`` it also sweeps the number of copies M (1 … 256) and draws the
vector env's throughput against M (python/benches/vector_env.svg is one
such figure).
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


def figure(points: list[tuple[int, float]], path: str) -> None:
    """Throughput (M agent-steps/s) against copies M, log₂ x axis, as SVG."""
    import math

    w, h, left, bottom, top, right = 560, 340, 70, 50, 40, 20
    top_rate = max(r for _, r in points) * 1.15 / 1e6
    xs = [math.log2(m) for m, _ in points]
    x0, x1 = min(xs), max(xs)

    def px(m):
        return left + (math.log2(m) - x0) / max(x1 - x0, 1e-9) * (w - left - right)

    def py(r):
        return h - bottom - r / 1e6 / top_rate * (h - bottom - top)

    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-family="sans-serif" font-size="12">',
           f'<rect width="{w}" height="{h}" fill="white"/>',
           f'<text x="{left}" y="22" font-size="14">vigil.env VectorEnv: hexagon (6 agents), kinematic plant, through Python</text>',
           f'<line x1="{left}" y1="{h - bottom}" x2="{w - right}" y2="{h - bottom}" stroke="black"/>',
           f'<line x1="{left}" y1="{top}" x2="{left}" y2="{h - bottom}" stroke="black"/>']
    for m, _ in points:
        out.append(f'<text x="{px(m):.1f}" y="{h - bottom + 18}" text-anchor="middle">{m}</text>')
    step = 0.5 if top_rate < 3 else 1.0
    v = 0.0
    while v <= top_rate:
        y = py(v * 1e6)
        out.append(f'<line x1="{left}" y1="{y:.1f}" x2="{w - right}" y2="{y:.1f}" stroke="#ddd"/>')
        out.append(f'<text x="{left - 6}" y="{y + 4:.1f}" text-anchor="end">{v:g}</text>')
        v += step
    out.append(f'<text x="{(left + w - right) / 2}" y="{h - 12}" text-anchor="middle">copies M</text>')
    out.append(f'<text x="16" y="{(top + h - bottom) / 2}" transform="rotate(-90 16 {(top + h - bottom) / 2})" '
               'text-anchor="middle">M agent-steps/s</text>')
    line = " ".join(f"{px(m):.1f},{py(r):.1f}" for m, r in points)
    out.append(f'<polyline points="{line}" fill="none" stroke="#1f77b4" stroke-width="2"/>')
    for m, r in points:
        out.append(f'<circle cx="{px(m):.1f}" cy="{py(r):.1f}" r="3.5" fill="#1f77b4"/>')
        out.append(f'<text x="{px(m):.1f}" y="{py(r) - 8:.1f}" text-anchor="middle">{r / 1e6:.2f}</text>')
    out.append("</svg>")
    with open(path, "w") as f:
        f.write("\n".join(out) + "\n")


def main() -> None:
    p = argparse.ArgumentParser(description="vigil.env's speed")
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--figure", help="also sweep the copies M and draw the vector env's throughput here (SVG)")
    args = p.parse_args()
    if args.figure:
        points = [(m, vector(args.repeats, copies=m)) for m in [1, 4, 16, 64, 256]]
        for m, r in points:
            print(f"VectorEnv, {m} copies: {r / 1e6:.2f} M agent-steps/s")
        figure(points, args.figure)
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
