#!/usr/bin/env python3
"""The antipodal swap, Vigil against navground's ORCA (issue 25, item 5).

N agents (radius 0.25 m, 1 m/s) evenly on a circle, each to the opposite
point; seed 0 exactly symmetric, seeds 1-4 jittered (5 cm, 3 deg, the same
starts for both: Vigil's `[initial] jitter`, read back from the world).
Success: every agent within 0.3 m of its goal by 60 s. dt 0.1 s.

* Vigil: `[scenario] kind = "antipodal"`, `[navigation] law = "goal"`, the
  safety filter on (margin 0.2 m), both plants, through the Python package
  `vigil` (or the `vigil` binary given as `--vigil-bin`, `$VIGIL_BIN`).
* navground 0.7: `ORCABehavior` (safety_margin 0.2, optimal speed 1 m/s,
  horizon 5 s), `BoundedStateEstimation` (range 5 m), a `WaypointsTask` to
  the goal (tolerance 0.3 m), with `OmnidirectionalKinematics` and with
  `TwoWheelsDifferentialDriveKinematics` (wheel axis 0.5 m), stepped by
  `World.update(dt)` from Python to read the positions every step.

Printed per N, method and seed: success, arrived, mean and max arrival (s),
closest surfaces (m), contacts (pairs that start to overlap), path
efficiency (straight line over path length, mean over arrived agents) and
wall-clock per simulated second. At N = 256 only the speed is measured
(seed 1). Navground's metrics are computed here from its positions, each
step, with the definitions of Vigil's summary (`src/sim/metrics/arrival.rs`).

Usage:
    python3 benches/antipodal.py [--agents 8 16 32] [--seeds 0 1 2 3 4] [--speed-agents 256] [--json]
Exits 0 with a message if navground or vigil is missing.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import shutil
import subprocess
import sys
import time

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

RADIUS = 0.25
SPEED = 1.0
MARGIN = 0.2
TOLERANCE = 0.3
DT = 0.1
DURATION = 60.0


def circle_radius(n: int) -> float:
    """The start circle: at least 4 m, wide enough for n agents 1.2 m apart."""
    return max(4.0, n * 1.2 / (2 * math.pi))


def world_text(n: int, seed: int, plant_dt: float = DT, duration: float = DURATION) -> str:
    jitter = "" if seed == 0 else "[initial]\njitter = { position = 0.05, heading_deg = 3.0 }\n"
    return (
        f'[world]\nname = "antipodal {n}"\nduration = {duration}\ndt = {plant_dt}\nseed = {seed}\n'
        f"[agent]\nradius = {RADIUS}\nspeed_max = {SPEED}\naccel_max = 2.0\nturn_rate_max_deg_s = 180.0\n"
        f'[scenario]\nkind = "antipodal"\nagents = {n}\nradius = {circle_radius(n)}\n'
        f"[navigation]\ntolerance = {TOLERANCE}\n"
        f'[safety]\nfilter = "cbf"\nmargin = {MARGIN}\n{jitter}'
    )


class Vigil:
    """Vigil through its Python package, or through its binary."""

    def __init__(self, binary: str | None):
        self.module = None
        self.binary = binary
        if binary is None:
            try:
                import vigil  # type: ignore

                self.module = vigil
            except ImportError:
                self.binary = os.environ.get("VIGIL_BIN") or shutil.which("vigil")

    def available(self) -> bool:
        return self.module is not None or bool(self.binary)

    def starts(self, n: int, seed: int):
        """The starts and goals of the world (x, y, heading rad; goal x, y)."""
        text = world_text(n, seed)
        if self.module is not None:
            scenario = self.module.World.from_toml(text).check()
        else:
            scenario = self._cli(["check", "--json"], text)
        poses = [(p["x"], p["y"], math.radians(p["heading_deg"])) for p in scenario["initial"]]
        goals = [tuple(g) for g in scenario["navigation"]["goals"]]
        return poses, goals

    def run(self, n: int, seed: int, plant: str, duration: float = DURATION) -> dict:
        text = world_text(n, seed, duration=duration)
        t0 = time.perf_counter()
        if self.module is not None:
            summary = self.module.run(self.module.World.from_toml(text), plant=plant, trajectory=False).summary
        else:
            summary = self._cli(["run", "--json", "--quiet", "--plant", plant], text)
        wall = time.perf_counter() - t0
        return {
            "success": bool(summary["success"]),
            "arrived": summary["arrived"],
            "arrival_mean": summary["arrival_time_mean"],
            "arrival_max": summary["arrival_time_max"],
            "closest": summary["min_separation"],
            "contacts": summary["contacts"],
            "efficiency": summary["path_efficiency"],
            "wall_per_sim_s": wall / duration,
            "deadlocks": summary["filter_deadlocks"],
        }

    def _cli(self, args, text):
        import tempfile

        with tempfile.NamedTemporaryFile("w", suffix=".toml", delete=False) as f:
            f.write(text)
        try:
            out = subprocess.run([self.binary, *args[:1], f.name, *args[1:]], capture_output=True, text=True)
            return json.loads(out.stdout)
        finally:
            os.unlink(f.name)


def navground_modules():
    try:
        from navground import core, sim  # type: ignore
    except Exception as e:  # ImportError, or a broken binary wheel
        return None, f"{type(e).__name__}: {e}"
    return (core, sim), None


def navground_run(mods, poses, goals, kinematics: str, duration: float = DURATION) -> dict:
    core, sim = mods
    world = sim.World()
    for (x, y, heading), goal in zip(poses, goals):
        if kinematics == "omni":
            kin = core.kinematics.OmnidirectionalKinematics(max_speed=SPEED, max_angular_speed=math.pi)
        else:
            kin = core.kinematics.TwoWheelsDifferentialDriveKinematics(max_speed=SPEED, wheel_axis=0.5)
        behavior = core.behaviors.ORCABehavior()
        behavior.optimal_speed = SPEED
        behavior.horizon = 5.0
        behavior.safety_margin = MARGIN
        task = sim.tasks.WaypointsTask(waypoints=[goal], loop=False, tolerance=TOLERANCE)
        estimation = sim.state_estimations.BoundedStateEstimation(range=5.0)
        agent = sim.Agent(radius=RADIUS, behavior=behavior, kinematics=kin, task=task, state_estimations=[estimation])
        agent.pose = core.Pose2((x, y), heading)
        world.add_agent(agent)
    agents = list(world.agents)
    n = len(agents)
    start = [tuple(a.position) for a in agents]
    last = list(start)
    path = [0.0] * n
    inside_since = [None] * n
    closest = math.inf
    touching: set = set()
    contacts = 0
    steps = int(round(duration / DT))
    t0 = time.perf_counter()
    for k in range(1, steps + 1):
        world.update(DT)
        t = k * DT
        now = [tuple(a.position) for a in agents]
        for i, (p, q) in enumerate(zip(now, last)):
            path[i] += math.dist(p, q)
            inside = math.dist(p, goals[i]) <= TOLERANCE
            inside_since[i] = (inside_since[i] if inside_since[i] is not None else t) if inside else None
        touching_now = set()
        for i in range(n):
            for j in range(i + 1, n):
                gap = math.dist(now[i], now[j]) - 2 * RADIUS
                closest = min(closest, gap)
                if gap < 0:
                    touching_now.add((i, j))
        contacts += len(touching_now - touching)
        touching = touching_now
        last = now
    wall = time.perf_counter() - t0
    arrived = [t for t in inside_since if t is not None]
    ratios = [
        (math.dist(goals[i], start[i]) / path[i] if path[i] > math.dist(goals[i], start[i]) else 1.0)
        for i in range(n)
        if inside_since[i] is not None
    ]
    return {
        "success": len(arrived) == n,
        "arrived": len(arrived),
        "arrival_mean": sum(arrived) / len(arrived) if arrived else None,
        "arrival_max": max(arrived) if arrived else None,
        "closest": closest,
        "contacts": contacts,
        "efficiency": sum(ratios) / len(ratios) if ratios else None,
        "wall_per_sim_s": wall / duration,
    }


def navground_speed(mods, poses, goals, kinematics: str, duration: float) -> float:
    """Wall-clock per simulated second of navground's own loop (no reading back)."""
    core, sim = mods
    world = sim.World()
    for (x, y, heading), goal in zip(poses, goals):
        kin = (
            core.kinematics.OmnidirectionalKinematics(max_speed=SPEED, max_angular_speed=math.pi)
            if kinematics == "omni"
            else core.kinematics.TwoWheelsDifferentialDriveKinematics(max_speed=SPEED, wheel_axis=0.5)
        )
        behavior = core.behaviors.ORCABehavior()
        behavior.optimal_speed, behavior.horizon, behavior.safety_margin = SPEED, 5.0, MARGIN
        agent = sim.Agent(
            radius=RADIUS,
            behavior=behavior,
            kinematics=kin,
            task=sim.tasks.WaypointsTask(waypoints=[goal], loop=False, tolerance=TOLERANCE),
            state_estimations=[sim.state_estimations.BoundedStateEstimation(range=5.0)],
        )
        agent.pose = core.Pose2((x, y), heading)
        world.add_agent(agent)
    steps = int(round(duration / DT))
    t0 = time.perf_counter()
    world.run(steps, DT)
    return (time.perf_counter() - t0) / duration


def fmt(v, digits=2):
    return "-" if v is None else (f"{v:.{digits}f}" if isinstance(v, float) else str(v))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--agents", type=int, nargs="+", default=[8, 16, 32])
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2, 3, 4])
    parser.add_argument("--speed-agents", type=int, nargs="*", default=[256])
    parser.add_argument("--speed-seconds", type=float, default=20.0)
    parser.add_argument("--vigil-bin", help="run Vigil through this binary rather than the Python package")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    mods, why = navground_modules()
    if mods is None:
        print(f"antipodal: navground is not installed ({why}); pip install 'navground>=0.7,<0.8'")
        return 0
    vigil = Vigil(args.vigil_bin)
    if not vigil.available():
        print("antipodal: neither the vigil package nor the vigil binary was found (pip install ./python, or --vigil-bin)")
        return 0
    rows = []
    methods = [("vigil physics", "physics"), ("vigil kinematic", "kinematic"), ("ORCA omni", "omni"), ("ORCA 2WDiff", "diff")]
    for n in args.agents:
        for seed in args.seeds:
            poses, goals = vigil.starts(n, seed)
            for name, which in methods:
                r = vigil.run(n, seed, which) if name.startswith("vigil") else navground_run(mods, poses, goals, which)
                rows.append({"agents": n, "seed": seed, "method": name, **r})
                if not args.json:
                    print(
                        f"N={n:3d} seed {seed} {name:16s} success {str(r['success']):5s} arrived {r['arrived']:3d} "
                        f"mean {fmt(r['arrival_mean'], 1):>5s} s max {fmt(r['arrival_max'], 1):>5s} s "
                        f"closest {fmt(r['closest'], 3)} m contacts {r['contacts']} efficiency {fmt(r['efficiency'], 3)} "
                        f"wall/sim {r['wall_per_sim_s'] * 1e3:.2f} ms",
                        flush=True,
                    )
    speed = []
    for n in args.speed_agents:
        poses, goals = vigil.starts(n, 1)
        for name, which in methods:
            if name.startswith("vigil"):
                wall = vigil.run(n, 1, which, duration=args.speed_seconds)["wall_per_sim_s"]
            else:
                wall = navground_speed(mods, poses, goals, which, args.speed_seconds)
            speed.append({"agents": n, "method": name, "wall_per_sim_s": wall})
            if not args.json:
                print(f"N={n} speed {name:16s} {wall * 1e3:.1f} ms of wall clock per simulated second", flush=True)
    if args.json:
        print(json.dumps({"runs": rows, "speed": speed}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
