"""The paper's Fig. 5 comparison from Python.

The naive ring (ring-naive.toml: γ = 90°, ⌈2π/γ⌉ = 4 agents) leaves gaps
through which the target escapes every footprint; the ring sized by eq. (14)
(ring-paper.toml: N_I* = 6) keeps it in view at every settled instant.
Both rings spin against the target's motion (φ̇ = −4.5°/s).

    python examples/fig5_comparison.py [OUT.png]

prints each world's coverage_settled and, when matplotlib is installed,
plots who sees the target over time (from run.trajectory["sees_target"])
into OUT.png (fig5.png by default).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

import vigil

WORLDS = Path(__file__).resolve().parents[2] / "worlds"


def who_sees(run: vigil.Run):
    """(times, seen[time, agent]) from the trajectory's agent rows."""
    traj = run.trajectory
    n = run.summary["agents"]
    t = traj["t"].reshape(-1, n)[:, 0]
    seen = traj["sees_target"].reshape(-1, n)
    return t, seen


def main(argv: list[str]) -> int:
    out = argv[1] if len(argv) > 1 else "fig5.png"
    runs = {}
    for name in ("ring-naive.toml", "ring-paper.toml"):
        world = vigil.World.load(str(WORLDS / name))
        run = vigil.run(world)
        runs[name] = (world, run)
        s = run.summary
        gap = s["longest_gap_s"]
        gap_text = f"{gap:.2f} s" if gap is not None else "none"
        rule = world.check()["formation"]["ring"]["rule"]
        print(
            f"{name:17s} {s['agents']} agents (rule {rule!r}): "
            f"coverage_settled = {s['coverage_settled']:.3f}, longest settled gap {gap_text}"
        )

    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: no figure (pip install matplotlib to get one)")
        return 0

    fig, axes = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
    for ax, (name, (world, run)) in zip(axes, runs.items()):
        t, seen = who_sees(run)
        n = seen.shape[1]
        dt = float(t[1] - t[0]) if len(t) > 1 else 0.1
        for i in range(n):
            # one bar per agent: a segment for every recorded time it sees the target
            on = t[seen[:, i]]
            ax.broken_barh([(x, dt) for x in on], (i - 0.4, 0.8), color="tab:green", linewidth=0)
        nobody = t[~seen.any(axis=1)]
        ax.broken_barh([(x, dt) for x in nobody], (n - 0.4, 0.8), color="tab:red", linewidth=0)
        settle = world.check()["settle_time"]
        ax.axvline(settle, color="0.4", linestyle="--", linewidth=1)
        ax.set_yticks(list(range(n)) + [n], [f"agent {i}" for i in range(n)] + ["nobody"])
        ax.set_ylim(-0.7, n + 0.7)
        ax.set_title(f"{name}: {n} agents, coverage_settled {run.summary['coverage_settled']:.3f}")
    axes[-1].set_xlabel("t (s)  (dashed: settle_time)")
    fig.suptitle("Fig. 5: who sees the target (green), nobody (red)")
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
