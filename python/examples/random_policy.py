"""A random policy on Vigil's PettingZoo environment, and the same on the
vector environment (M copies stepped in Rust).

    python examples/random_policy.py [--world worlds/ring-paper.toml] [--copies 16]

Prints each episode's return (the team's: steps after which some footprint
held the target, less a penalty per contact) and the vector env's speed.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

import vigil
from vigil.env import SurveillanceEnv, VectorEnv

WORLD = Path(__file__).resolve().parents[2] / "worlds" / "ring-paper.toml"


def main() -> None:
    p = argparse.ArgumentParser(description="a random policy on vigil.env")
    p.add_argument("--world", default=str(WORLD))
    p.add_argument("--copies", type=int, default=16)
    p.add_argument("--seconds", type=float, default=10.0, help="episode length, s [10]")
    args = p.parse_args()
    world = vigil.World.load(args.world)
    world = world.with_values({"world.duration": args.seconds, "world.settle_time": args.seconds / 2})

    env = SurveillanceEnv(world)
    for episode in range(3):
        obs, _ = env.reset(seed=episode)
        total = 0.0
        while env.agents:
            actions = {a: env.action_space(a).sample() for a in env.agents}
            obs, rewards, _, _, _ = env.step(actions)
            total += next(iter(rewards.values()), 0.0)
        print(f"episode {episode}: return {total:.1f} over {round(args.seconds / world.dt)} steps")

    venv = VectorEnv(world, copies=args.copies)
    venv.action_space.seed(0)
    venv.reset(seed=0)
    steps = 200
    t = time.perf_counter()
    for _ in range(steps):
        venv.step(venv.action_space.sample())
    wall = time.perf_counter() - t
    rate = args.copies * world.agents * steps / wall
    print(f"vector env: {args.copies} copies × {world.agents} agents, {rate / 1e6:.2f} M agent-steps/s")


if __name__ == "__main__":
    main()
