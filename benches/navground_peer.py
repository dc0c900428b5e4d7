#!/usr/bin/env python3
"""Throughput of navground (PyPI: navground) as a
peer to Vigil's physics plant (`cargo bench --bench physics`): agent-steps per
second for N agents, measured in one run on the same machine.

Set-up, per N (default N = 10, 100, 1000):

* `navground.sim.World` with N `navground.sim.Agent`s, radius 0.25 m;
* kinematics `TwoWheelsDifferentialDriveKinematics(max_speed=2, wheel_axis=0.5)`
  (registered name "2WDiff"; max angular speed follows as 2*2/0.5 = 8 rad/s);
* behaviour `DummyBehavior` ("Dummy": heads straight for its target, no
  obstacle avoidance), optimal speed 2 m/s, no state estimation (Dummy reads
  none, so there are no neighbour queries for sensing), control every step;
* agents scattered uniformly in a square of side sqrt(N)*3 m (1 agent / 9 m^2),
  random headings, then spread apart with `World.space_agents_apart`;
* each agent's target is a point 1000 km away in a random direction, so it
  never arrives;
* by default the square is made periodic (`World.set_lattice` on both axes),
  so the density stays the same however long the run is; `--no-lattice`
  leaves the plane open (agents then spread out and collide less over time);
* time step 0.01 s, stepped with navground's own plain loop
  `World.run(steps, dt)` (C++, no recording, no Experiment), or with
  `--stepper update` a Python loop of `World.update(dt)`.

navground's `World.update` does, per step: each agent's task/state
estimation/behaviour/controller update, kinematic actuation (pose integrated
from the commanded twist, no dynamics), a rebuild of the agents' STR-tree,
and collision resolution (overlapping discs are pushed apart and the
velocity's approaching component removed) unless `--ignore-collisions`.
It runs on one thread: there is no threading knob for a single world (only
`Experiment.run(number_of_threads=...)`, which runs independent runs in
parallel). The BLAS/OpenMP thread counts of numpy are pinned to 1 below so
that nothing else runs beside it; `cpu_per_wall` in the output shows it.

Timing: warm up, calibrate the number of steps so that one repeat takes at
least `--min-wall` seconds (bounded by `--max-steps` and by a per-N budget),
time 3 repeats with time.perf_counter and report the median.

Usage:
    python3 benches/navground_peer.py [--agents 10 100 1000] [--json]
Needs `pip install 'navground>=0.7,<0.8'`; exits 0 with a message if it is
missing.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import random
import statistics
import sys
import time

# Keep numpy's thread pools (pulled in by navground) to one thread.
for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

DT = 0.01
RADIUS = 0.25
MAX_SPEED = 2.0
WHEEL_AXIS = 0.5
SPACING = 3.0  # square side = sqrt(N) * SPACING  ->  SPACING^2 m^2 per agent
TARGET_DISTANCE = 1.0e6


def import_navground():
    try:
        import navground
        from navground import core, sim
        from navground.core.behaviors import DummyBehavior
        from navground.core.kinematics import TwoWheelsDifferentialDriveKinematics
    except Exception as e:  # ImportError, or a broken binary wheel
        return None, f"{type(e).__name__}: {e}"
    return (navground, core, sim, DummyBehavior, TwoWheelsDifferentialDriveKinematics), None


def navground_version(ng, sim) -> str:
    try:
        from importlib.metadata import version

        return version("navground")
    except Exception:
        return str(sim.get_build_info()).split("|")[0]


def build_world(mods, n: int, seed: int, lattice: bool, ignore_collisions: bool):
    _, core, sim, DummyBehavior, Kinematics = mods
    rng = random.Random(seed)
    side = math.sqrt(n) * SPACING
    world = sim.World()
    for _ in range(n):
        kinematics = Kinematics(max_speed=MAX_SPEED, wheel_axis=WHEEL_AXIS)
        behavior = DummyBehavior()
        behavior.optimal_speed = MAX_SPEED
        agent = sim.Agent(radius=RADIUS, behavior=behavior, kinematics=kinematics)
        x, y = rng.uniform(0.0, side), rng.uniform(0.0, side)
        agent.pose = core.Pose2((x, y), rng.uniform(-math.pi, math.pi))
        a = rng.uniform(-math.pi, math.pi)
        behavior.target = core.Target.Point(
            (x + TARGET_DISTANCE * math.cos(a), y + TARGET_DISTANCE * math.sin(a))
        )
        world.add_agent(agent)
    if lattice:
        world.set_lattice(0, (0.0, side))
        world.set_lattice(1, (0.0, side))
    world.space_agents_apart(0.0, False, 100)
    world.ignore_collisions = ignore_collisions
    return world


def make_stepper(world, stepper: str):
    if stepper == "run":
        return lambda steps: world.run(steps, DT)

    def loop(steps):
        update = world.update
        for _ in range(steps):
            update(DT)

    return loop


def measure(mods, n, args):
    world = build_world(mods, n, args.seed, not args.no_lattice, args.ignore_collisions)
    step = make_stepper(world, args.stepper)
    # Warm up: past the initial turn towards the targets (~0.4 s sim at
    # 8 rad/s) and let caches settle.
    step(args.warmup_steps)
    # Calibrate: steps for one repeat to take >= min_wall, within the budget.
    probe = max(10, 20_000 // n)
    t0 = time.perf_counter()
    step(probe)
    per_step = max((time.perf_counter() - t0) / probe, 1e-9)
    steps = math.ceil(args.min_wall / per_step)
    steps = min(steps, args.max_steps, max(1, int(args.budget / (args.repeats * per_step))))
    steps = max(steps, 1)
    walls, cpus = [], []
    for _ in range(args.repeats):
        c0 = time.process_time()
        t0 = time.perf_counter()
        step(steps)
        walls.append(time.perf_counter() - t0)
        cpus.append(time.process_time() - c0)
    median = statistics.median(walls)
    agents = world.agents
    mean_speed = sum(math.hypot(*a.twist.velocity) for a in agents) / len(agents)
    return {
        "agents": n,
        "steps": steps,
        "repeats": args.repeats,
        "wall_s": walls,
        "median_step_us": median / steps * 1e6,
        "agent_steps_per_s": n * steps / median,
        "cpu_per_wall": sum(cpus) / sum(walls),
        "contacts_last_step": len(world.collisions),
        "mean_speed_m_s": mean_speed,
        "sim_time_s": world.time,
    }


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--agents", type=int, nargs="+", default=[10, 100, 1000])
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--min-wall", type=float, default=1.0, help="s per repeat (min)")
    p.add_argument("--budget", type=float, default=20.0, help="s of timed stepping per N (max)")
    p.add_argument("--max-steps", type=int, default=200_000)
    p.add_argument("--warmup-steps", type=int, default=100)
    p.add_argument("--stepper", choices=["run", "update"], default="run",
                   help="World.run(steps, dt) in C++, or a Python loop of World.update(dt)")
    p.add_argument("--no-lattice", action="store_true", help="open plane instead of a periodic square")
    p.add_argument("--ignore-collisions", action="store_true", help="skip navground's collision resolution")
    p.add_argument("--seed", type=int, default=1)
    args = p.parse_args()

    mods, err = import_navground()
    if mods is None:
        msg = f"navground unavailable ({err}); install with: pip install 'navground>=0.7,<0.8'"
        if args.json:
            print(json.dumps({"navground": None, "skipped": msg}))
        else:
            print(f"navground: skipped: {msg}")
        return 0
    ng, core, sim = mods[0], mods[1], mods[2]

    t_start = time.perf_counter()
    results = [measure(mods, n, args) for n in args.agents]
    total = time.perf_counter() - t_start

    config = {
        "dt": DT,
        "radius": RADIUS,
        "max_speed": MAX_SPEED,
        "wheel_axis": WHEEL_AXIS,
        "area_per_agent_m2": SPACING**2,
        "behavior": "Dummy",
        "kinematics": "2WDiff",
        "state_estimation": None,
        "stepper": "World.run" if args.stepper == "run" else "World.update (Python loop)",
        "lattice": not args.no_lattice,
        "collisions": not args.ignore_collisions,
        "float": "double" if sim.uses_doubles() else "float",
    }
    if args.json:
        print(json.dumps({
            "navground": navground_version(ng, sim),
            "python": platform.python_version(),
            "cpus": os.cpu_count(),
            "config": config,
            "results": results,
            "total_s": total,
        }, indent=2))
    else:
        print(f"# navground {navground_version(ng, sim)} ({config['float']}), "
              f"{config['stepper']}, lattice={config['lattice']}, "
              f"collisions={config['collisions']}, dt={DT}")
        for r in results:
            print(f"navground N={r['agents']} steps={r['steps']} "
                  f"median_step_us={r['median_step_us']:.2f} "
                  f"agent_steps_per_s={r['agent_steps_per_s']:.4g} "
                  f"cpu_per_wall={r['cpu_per_wall']:.2f} "
                  f"contacts_last_step={r['contacts_last_step']} "
                  f"mean_speed={r['mean_speed_m_s']:.2f}")
        print(f"# total {total:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
