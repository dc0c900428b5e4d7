"""Your own controller on Vigil's plant: a hand-written proportional law
against the paper's (eq. 5) on the Fig. 2 hexagon.

    python examples/own_controller.py [--plant physics|kinematic]

Each step, for every agent i, the controller

1. computes its slot point  p*ᵢ = r_VL1 + dᵢ·(cos(φ + αᵢ), sin(φ + αᵢ))
   from sim.state()["leaders"] (VL1's position and the frame angle φ) and
   the slots (dᵢ, αᵢ) that world.check() resolves, and the slot point's
   velocity by differencing it over the step;
2. asks for the velocity  v_des = ṗ*ᵢ + k_p·(p*ᵢ − rᵢ): ride with the slot
   and close the gap proportionally;
3. turns toward v_des and matches its speed:
   ω = k_θ·wrap(∠v_des − θᵢ),  u = k_v·(clip(|v_des|, V_min, V_max) − vᵢ).

The commands pass through the same limits and actuators as the paper's
law. It prints both runs' formation errors (the metrics measure the truth
either way).
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np

import vigil

WORLD = Path(__file__).resolve().parents[2] / "worlds" / "hexagon.toml"

K_P = 0.8  # 1/s: velocity asked per metre of position error
K_THETA = 3.0  # 1/s: turn rate per radian of heading error
K_V = 2.0  # 1/s: acceleration per m/s of speed error


def slot_points(state, d, alpha):
    lead = state["leaders"]
    angle = lead["frame_angle"] + alpha
    return np.stack([lead["x1"] + d * np.cos(angle), lead["y1"] + d * np.sin(angle)], axis=1)


def wrap(a):
    return (a + np.pi) % (2.0 * np.pi) - np.pi


def proportional_run(world: vigil.World, plant: str):
    scenario = world.check()
    slots = scenario["formation"]["slots"]
    d = np.array([s["d"] for s in slots])
    alpha = np.radians([s["alpha_deg"] for s in slots])
    v_min, v_max = scenario["agent"]["speed_min"], scenario["agent"]["speed_max"]
    dt = world.dt
    steps = round(world.duration / dt)

    sim = vigil.Simulation(world, plant=plant)
    state = sim.state()
    target = slot_points(state, d, alpha)
    target_velocity = np.zeros_like(target)
    for _ in range(steps):
        pos = np.stack([state["x"], state["y"]], axis=1)
        v_des = target_velocity + K_P * (target - pos)
        heading = np.arctan2(v_des[:, 1], v_des[:, 0])
        speed = np.clip(np.hypot(v_des[:, 0], v_des[:, 1]), v_min, v_max)
        omega = K_THETA * wrap(heading - state["theta"])
        u = K_V * (speed - state["v"])
        sim.step(np.column_stack([omega, u]))
        state = sim.state()
        new_target = slot_points(state, d, alpha)
        target_velocity = (new_target - target) / dt
        target = new_target
    pos = np.stack([state["x"], state["y"]], axis=1)
    final_gap = np.hypot(*(pos - target).T)
    return sim.summary(), final_gap


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--plant", default="physics", choices=["physics", "kinematic"])
    args = parser.parse_args()

    world = vigil.World.load(str(WORLD))
    paper = vigil.run(world, plant=args.plant, trajectory=False).summary
    mine, gap = proportional_run(world, args.plant)

    def row(label, s):
        conv = s["converged_at_s"]
        conv_text = f"{conv:6.2f} s" if conv is not None else "   never"
        return (
            f"{label:26s} converged {conv_text}   distance error rms {s['distance_error_rms']:.3e} m "
            f"(max {s['distance_error_max']:.3e})   angle error rms {s['angle_error_rms_deg']:.3e}° "
            f"(max {s['angle_error_max_deg']:.3e}°)   contacts {s['contacts']}"
        )

    print(f"{world.name}: {world.agents} agents, {world.duration:g} s on the {args.plant} plant;")
    print(f"errors after settle_time = {world.check()['settle_time']:g} s:")
    print(row("the paper's law (eq. 5)", paper))
    print(row("proportional (k_p = %.1f)" % K_P, mine))
    print(f"proportional: final distance to the slot points {gap.max():.3e} m at worst")
    ratio = mine["distance_error_rms"] / paper["distance_error_rms"] if paper["distance_error_rms"] else math.inf
    print(f"the proportional law's rms distance error is {ratio:.3g}× the paper's")


if __name__ == "__main__":
    main()
