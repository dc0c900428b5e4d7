"""Learning environments on Vigil's plants: a PettingZoo ``ParallelEnv``
(one agent per robot), a single-robot Gymnasium ``Env``, and a Gymnasium
``VectorEnv`` that steps M copies of a world in one call in Rust, on every
core, without the GIL.

Observation (float32, per robot, in its own frame: x forward along its
heading, y to its left; relative to it), ``11 + 5k`` wide for ``k``
neighbours:

====== ==============================================================
index  value
====== ==============================================================
0, 1   its speed v (m/s) and turn rate ω (rad/s)
2      1 when the team knows a target (its estimate with ``[tracking]``,
       otherwise the truth), else 0 (and 3–6 are 0)
3, 4   the target's position (m)
5, 6   the target's velocity relative to the robot's (m/s)
7, 8   its slot point (its goal in a navigation task) (m)
9, 10  the slot point's velocity relative to the robot's (m/s)
11+5j  its j-th nearest live neighbour within the sensor's far range:
       position (2), relative velocity (2), 1 (all 0 when none)
====== ==============================================================

Action: (ω, u) in [−1, 1]², clipped, times the world's ω_max and u_max;
it then goes through the world's limits, safety filter, grip and
actuators. Reward (the team's, the same for every robot): 1 for a step
after which some footprint held the target, 0 otherwise — or, in a world
without a target and sensors, minus the live robots' mean distance to
their slot points (m) — less ``contact_penalty`` per contact that started
in the step. Episodes are truncated at the world's duration; a robot that
fails (``[[event]] agent_fail``) is terminated. ``reset(seed=s)`` runs the
world with world seed ``s`` (the world's own seed when None): the same
seed gives the same episode bit for bit.
"""

from __future__ import annotations

import functools
from typing import Any, Optional, Union

import numpy as np

try:
    import gymnasium
    from gymnasium import spaces
    from gymnasium.vector.utils import batch_space
    from pettingzoo import ParallelEnv
except ImportError as e:  # pragma: no cover - the message is the point
    raise ImportError(
        "vigil.env needs gymnasium and pettingzoo: pip install 'vigil[env]' (or gymnasium pettingzoo)"
    ) from e

from . import Simulation, World
from ._vigil import VectorSimulation

WorldLike = Union[World, str]


def _world(world: WorldLike) -> World:
    return World.load(world) if isinstance(world, str) else world


def _limits(world: World) -> tuple[float, float]:
    agent = world.check()["agent"]
    turn, accel = np.radians(agent["turn_rate_max_deg_s"]), agent["accel_max"]
    if not (np.isfinite(turn) and np.isfinite(accel)):
        raise ValueError(
            f"{world.name}: actions in [-1, 1] are scaled by the world's limits: expected finite [agent] "
            "turn_rate_max_deg_s and accel_max"
        )
    return float(turn), float(accel)


def _width(neighbours: int) -> int:
    return 11 + 5 * neighbours


def _picture(state: dict, size: int = 320) -> np.ndarray:
    """The robots (blue, a tick along the heading) and the target (red) as
    an RGB image, the view fitted to them."""
    image = np.full((size, size, 3), 255, dtype=np.uint8)
    xs, ys = list(state["x"]), list(state["y"])
    target = state.get("target")
    if target is not None:
        xs.append(target["x"])
        ys.append(target["y"])
    lo_x, hi_x, lo_y, hi_y = min(xs), max(xs), min(ys), max(ys)
    span = max(hi_x - lo_x, hi_y - lo_y, 1.0) * 1.15
    cx, cy = (lo_x + hi_x) / 2, (lo_y + hi_y) / 2

    def pixel(x, y):
        return int((x - cx) / span * size + size / 2), int(size / 2 - (y - cy) / span * size)

    def dot(x, y, r, colour):
        px, py = pixel(x, y)
        yy, xx = np.ogrid[:size, :size]
        image[(xx - px) ** 2 + (yy - py) ** 2 <= r * r] = colour

    for x, y, th in zip(state["x"], state["y"], state["theta"]):
        dot(x, y, 4, (40, 90, 200))
        for k in range(1, 8):
            px, py = pixel(x + np.cos(th) * span * k / 400, y + np.sin(th) * span * k / 400)
            if 0 <= px < size and 0 <= py < size:
                image[py, px] = (0, 0, 0)
    if target is not None:
        dot(target["x"], target["y"], 5, (220, 40, 40))
    return image


class _Episodes:
    """What both single-world environments keep: the world, the plant, the
    render mode, the observation's neighbours, the contact penalty, the
    actions' scale, the episode's length and the default seed."""

    def _configure(self, world, plant, render_mode, neighbours, contact_penalty) -> None:
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode: expected None or 'rgb_array', got {render_mode!r}")
        self.world = _world(world)
        self.metadata = {**self.metadata, "render_fps": round(1.0 / self.world.dt)}
        self.plant = plant
        self.render_mode = render_mode
        self.neighbours = neighbours
        self.contact_penalty = contact_penalty
        self._scale = np.array(_limits(self.world))
        self._steps = round(self.world.duration / self.world.dt)
        self._seed = self.world.check()["seed"]
        self._sim: Optional[Simulation] = None

    def _start(self, seed: Optional[int]) -> None:
        seed = self._seed if seed is None else int(seed)
        self._sim = Simulation(self.world.with_values({"world.seed": seed}), self.plant)

    def render(self):
        if self.render_mode is None or self._sim is None:
            return None
        return _picture(self._sim.state())


class SurveillanceEnv(_Episodes, ParallelEnv):
    """A world as a PettingZoo ``ParallelEnv``: agents ``robot_0`` …
    ``robot_{N-1}``, the observation, action and reward of the module
    docs."""

    metadata = {"name": "vigil_surveillance_v0", "render_modes": ["rgb_array"], "is_parallelizable": True}

    def __init__(
        self,
        world: WorldLike,
        plant: str = "kinematic",
        render_mode: Optional[str] = None,
        neighbours: int = 4,
        contact_penalty: float = 1.0,
    ):
        self._configure(world, plant, render_mode, neighbours, contact_penalty)
        self.possible_agents = [f"robot_{i}" for i in range(self.world.agents)]
        self._index = {a: i for i, a in enumerate(self.possible_agents)}
        self.agents: list[str] = []
        self._observation_space = spaces.Box(-np.inf, np.inf, (_width(neighbours),), np.float32)
        self._action_space = spaces.Box(-1.0, 1.0, (2,), np.float32)

    @functools.lru_cache(maxsize=None)
    def observation_space(self, agent: str) -> spaces.Box:
        return self._observation_space

    @functools.lru_cache(maxsize=None)
    def action_space(self, agent: str) -> spaces.Box:
        return self._action_space

    def _observations(self) -> dict[str, np.ndarray]:
        obs = self._sim.observe(self.neighbours)
        if len(self.agents) == len(self.possible_agents):
            return dict(zip(self.agents, obs))
        return {a: obs[self._index[a]] for a in self.agents}

    def reset(self, seed: Optional[int] = None, options: Optional[dict] = None):
        self._start(seed)
        self.agents = [a for a, alive in zip(self.possible_agents, self._sim.alive) if alive]
        return self._observations(), {a: {} for a in self.agents}

    def step(self, actions: dict[str, Any]):
        if self._sim is None:
            raise RuntimeError("step() before reset()")
        commands = np.zeros((len(self.possible_agents), 2))
        if actions:
            rows = np.fromiter((self._index[a] for a in actions), dtype=np.intp, count=len(actions))
            wanted = np.asarray(list(actions.values()), dtype=np.float64).reshape(len(actions), 2)
            commands[rows] = np.clip(wanted, -1.0, 1.0) * self._scale
        self._sim.step(commands)
        reward = float(self._sim.reward(self.contact_penalty))
        alive = self._sim.alive
        truncated = self._sim.steps >= self._steps
        acting = self.agents
        obs = self._observations()
        rewards = dict.fromkeys(acting, reward)
        if alive.all():
            terminations = dict.fromkeys(acting, False)
        else:
            terminations = {a: not bool(alive[self._index[a]]) for a in acting}
        truncations = dict.fromkeys(acting, truncated)
        infos = {a: {} for a in acting}
        self.agents = [] if truncated else [a for a in acting if not terminations[a]]
        return obs, rewards, terminations, truncations, infos

    def close(self):
        self._sim = None


class SingleAgentEnv(_Episodes, gymnasium.Env):
    """One robot of a world as a Gymnasium ``Env``; the others follow the
    paper's law (eq. 5) on their true states, every step, through the
    world's limits, safety filter and actuators (not a navigation task's
    go-to-goal law, nor the controller's period, latency or noise).
    Observation, action and reward as in the module docs."""

    metadata = {"render_modes": ["rgb_array"]}

    def __init__(
        self,
        world: WorldLike,
        agent: int = 0,
        plant: str = "kinematic",
        render_mode: Optional[str] = None,
        neighbours: int = 4,
        contact_penalty: float = 1.0,
    ):
        self._configure(world, plant, render_mode, neighbours, contact_penalty)
        if not 0 <= agent < self.world.agents:
            raise ValueError(f"agent: expected 0 … {self.world.agents - 1}, got {agent}")
        self.agent = agent
        self.observation_space = spaces.Box(-np.inf, np.inf, (_width(neighbours),), np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, (2,), np.float32)

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        super().reset(seed=seed)
        self._start(seed)
        return self._sim.observe(self.neighbours)[self.agent], {}

    def step(self, action):
        if self._sim is None:
            raise RuntimeError("step() before reset()")
        commands = self._sim.law_commands()
        commands[self.agent] = np.clip(np.asarray(action, dtype=np.float64), -1.0, 1.0) * self._scale
        self._sim.step(commands)
        obs = self._sim.observe(self.neighbours)[self.agent]
        reward = float(self._sim.reward(self.contact_penalty))
        terminated = not bool(self._sim.alive[self.agent])
        truncated = self._sim.steps >= self._steps
        return obs, reward, terminated, truncated, {}


class VectorEnv(gymnasium.vector.VectorEnv):
    """M copies of a world stepped together in Rust: observations (M, N,
    width) float32, actions (M, N, 2) in [−1, 1], rewards (M,) (the team's),
    truncation at the world's duration, no termination. Autoreset is
    Gymnasium's next-step mode: the step after a copy's episode ends starts
    its next episode (reward 0, not terminated or truncated), with world
    seed ``M`` more than its last."""

    metadata = {"autoreset_mode": gymnasium.vector.AutoresetMode.NEXT_STEP}

    def __init__(
        self,
        world: WorldLike,
        copies: int,
        plant: str = "kinematic",
        neighbours: int = 4,
        contact_penalty: float = 1.0,
    ):
        self.world = _world(world)
        self._sim = VectorSimulation(self.world, copies, plant, neighbours, contact_penalty)
        self.num_envs = copies
        n, width = self.world.agents, self._sim.observation_width
        self.single_observation_space = spaces.Box(-np.inf, np.inf, (n, width), np.float32)
        self.single_action_space = spaces.Box(-1.0, 1.0, (n, 2), np.float32)
        self.observation_space = batch_space(self.single_observation_space, copies)
        self.action_space = batch_space(self.single_action_space, copies)
        self._seeds = np.zeros(copies, dtype=np.uint64)
        self._autoreset = np.zeros(copies, dtype=bool)
        self._default_seed = self.world.check()["seed"]

    def reset(self, *, seed: Optional[Union[int, list[int]]] = None, options: Optional[dict] = None):
        if seed is None:
            seeds = [self._default_seed + j for j in range(self.num_envs)]
        elif isinstance(seed, (int, np.integer)):
            seeds = [int(seed) + j for j in range(self.num_envs)]
        else:
            seeds = [int(s) for s in seed]
            if len(seeds) != self.num_envs:
                raise ValueError(f"seed: expected {self.num_envs} seeds, got {len(seeds)}")
        self._seeds = np.array(seeds, dtype=np.uint64)
        self._autoreset[:] = False
        return self._sim.reset(seeds), {}

    def step(self, actions):
        actions = np.asarray(actions, dtype=np.float64)
        restart = self._autoreset.copy()
        self._seeds[restart] += np.uint64(self.num_envs)
        obs, rewards, truncated = self._sim.step(actions, restart.tolist(), self._seeds.tolist())
        terminated = np.zeros(self.num_envs, dtype=bool)
        self._autoreset = truncated.copy()
        return obs, rewards, terminated, truncated, {}
