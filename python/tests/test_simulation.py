"""vigil.Simulation stepped from Python against vigil.run: same world,
seed and commands give identical results.

- step() with no commands to the end: the same summary (timing keys
  aside) and the same agent states as every trajectory row;
- step(sim.law_commands()): the same again (worlds whose law runs every
  step on exact self-knowledge: no controller period, latency, noise or
  tracking, where the law's command now is the one that acts now);
- run(k) (the Rust loop) mixed with step(): the same again."""

from __future__ import annotations

import math
import os
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.dirname(__file__))
from conftest import META_KEYS, TIMING_KEYS, strip_timing, world_path  # noqa: E402

import vigil  # noqa: E402

PLANTS = ["physics", "kinematic"]

# (world file, values that shorten it or None): law every step, exact
# self-knowledge; commands passed back in must give the same run.
LAW_WORLDS = [
    ("hexagon.toml", None),  # full length
    ("obstacles.toml", {"world.duration": 40.0, "world.settle_time": 20.0}),  # friction, contacts
    ("ring-paper.toml", {"world.duration": 20.0, "world.settle_time": 10.0}),  # a target and sensors
    ("crossing.toml", {"world.duration": 20.0, "world.settle_time": 10.0}),  # the safety filter
    ("ring-fault-hold.toml", {"world.duration": 70.0, "world.settle_time": 30.0}),  # agent 2 fails at 60 s
]

# step() alone: controller period, latency and noise; tracking; events.
STEP_ONLY_WORLDS = [
    ("ring-paper-real.toml", {"world.duration": 20.0, "world.settle_time": 10.0}),
    ("ring-paper-tracked.toml", {"world.duration": 20.0, "world.settle_time": 10.0}),
    ("ring-fault-respace.toml", {"world.duration": 70.0, "world.settle_time": 30.0}),
]


def _world(name, values):
    w = vigil.World.load(world_path(name))
    return w.with_values(values) if values else w


def _reference(world, plant):
    run = vigil.run(world, plant=plant)
    return run, run.summary, run.trajectory


def _metrics(summary):
    return {k: v for k, v in summary.items() if k not in TIMING_KEYS | META_KEYS}


def _angle_diff_deg(a, b):
    return (np.asarray(a) - np.asarray(b) + 180.0) % 360.0 - 180.0


def _assert_state_matches_rows(state, traj, rows, label):
    """The state now against trajectory rows `rows` (one per agent)."""
    for got_key, col in (("x", "x"), ("y", "y"), ("v", "speed")):
        got = state[got_key]
        want = traj[col][rows]
        assert np.array_equal(got, want), (
            f"{label}: state[{got_key!r}] != trajectory {col!r}: "
            f"max |diff| {np.max(np.abs(got - want))!r}, first {got[0]!r} vs {want[0]!r}"
        )
    d = _angle_diff_deg(np.degrees(state["theta"]), traj["heading_deg"][rows])
    assert np.max(np.abs(d)) < 1e-9, f"{label}: theta vs heading_deg off by {np.max(np.abs(d))}°"
    w = np.degrees(state["omega"]) - traj["turn_rate_deg_s"][rows]
    assert np.max(np.abs(w)) < 1e-9, f"{label}: omega vs turn_rate_deg_s off by {np.max(np.abs(w))}°/s"


class _Stepper:
    """Steps a Simulation to the end, comparing every recorded step's state
    with the reference trajectory."""

    def __init__(self, world, plant, traj, summary, label):
        self.sim = vigil.Simulation(world, plant=plant)
        self.n = len(self.sim)
        self.traj = traj
        self.steps = summary["steps"]
        self.every = max(1, int(world.check()["record_every"]))
        self.label = label
        assert self.n == summary["agents"], f"{label}: len(sim) {self.n} != agents {summary['agents']}"
        assert len(traj["x"]) % self.n == 0
        self.times = len(traj["x"]) // self.n
        self.recorded = 0
        self._check_now()

    def _check_now(self):
        k = self.sim.steps
        if k % self.every == 0 or k == self.steps:
            rows = np.arange(self.recorded * self.n, (self.recorded + 1) * self.n)
            assert self.recorded < self.times, f"{self.label}: more recorded steps than rows"
            _assert_state_matches_rows(self.sim.state(), self.traj, rows, f"{self.label} at step {k}")
            self.recorded += 1

    def step(self, commands=None):
        if commands is None:
            self.sim.step()
        else:
            self.sim.step(commands)
        self._check_now()

    def finish(self):
        assert self.sim.steps == self.steps
        assert self.recorded == self.times, f"{self.label}: compared {self.recorded} of {self.times} recorded times"


def _assert_summary(sim, summary, label):
    got = _metrics(sim.summary())
    want = _metrics(summary)
    assert set(got) == set(want), (
        f"{label}: sim.summary() keys: extra {sorted(set(got) - set(want))}, "
        f"missing {sorted(set(want) - set(got))}"
    )
    diff = {k: (got[k], want[k]) for k in want if got[k] != want[k]}
    assert not diff, f"{label}: sim.summary() differs from vigil.run (sim, run): {diff}"


@pytest.mark.parametrize("plant", PLANTS)
@pytest.mark.parametrize("name,values", LAW_WORLDS + STEP_ONLY_WORLDS)
def test_step_without_commands_equals_run(name, values, plant):
    world = _world(name, values)
    _, summary, traj = _reference(world, plant)
    label = f"{name} [{plant}] step()"
    s = _Stepper(world, plant, traj, summary, label)
    for _ in range(summary["steps"]):
        s.step()
    s.finish()
    assert s.sim.time == pytest.approx(summary["steps"] * world.dt, rel=1e-12)
    _assert_summary(s.sim, summary, label)


@pytest.mark.parametrize("plant", PLANTS)
@pytest.mark.parametrize("name,values", LAW_WORLDS)
def test_step_with_law_commands_equals_run(name, values, plant):
    world = _world(name, values)
    _, summary, traj = _reference(world, plant)
    label = f"{name} [{plant}] step(law_commands())"
    s = _Stepper(world, plant, traj, summary, label)
    n = len(s.sim)
    for _ in range(summary["steps"]):
        c = s.sim.law_commands()
        assert c.shape == (n, 2) and c.dtype == np.float64
        s.step(c)
    s.finish()
    _assert_summary(s.sim, summary, label)


@pytest.mark.parametrize("plant", PLANTS)
@pytest.mark.parametrize("name,values", LAW_WORLDS[:3] + STEP_ONLY_WORLDS[:1])
def test_rust_run_mixed_with_steps_equals_run(name, values, plant):
    world = _world(name, values)
    _, summary, traj = _reference(world, plant)
    total = summary["steps"]
    sim = vigil.Simulation(world, plant=plant)
    first = total // 3
    sim.run(first)
    assert sim.steps == first
    for _ in range(7):
        sim.step()
    sim.run(total - first - 7)
    assert sim.steps == total
    label = f"{name} [{plant}] run(k) + step()"
    n = len(sim)
    _assert_state_matches_rows(sim.state(), traj, np.arange(len(traj["x"]) - n, len(traj["x"])), label)
    _assert_summary(sim, summary, label)


def test_initial_state_is_the_first_trajectory_row():
    world = vigil.World.load(world_path("ring-paper.toml"))
    run = vigil.run(world, duration=1.0)
    sim = vigil.Simulation(world)
    assert sim.steps == 0 and sim.time == 0.0
    _assert_state_matches_rows(sim.state(), run.trajectory, np.arange(len(sim)), "t = 0")
    target = sim.state()["target"]
    assert target is not None
    assert target["x"] == 0.0 and target["y"] == 0.0
    assert target["heading"] == pytest.approx(0.0, abs=1e-15)
    assert target["speed"] == pytest.approx(1.4, rel=1e-15)


def test_target_state_follows_the_trajectory():
    world = vigil.World.load(world_path("ring-paper.toml"))
    run = vigil.run(world, duration=10.0)
    sim = vigil.Simulation(world)
    sim.run(1000)
    tgt = sim.state()["target"]
    rows = run.trajectory["target"]
    assert rows["t"][-1] == pytest.approx(10.0)
    assert tgt["x"] == pytest.approx(rows["x"][-1], abs=1e-12)
    assert tgt["y"] == pytest.approx(rows["y"][-1], abs=1e-12)
    assert tgt["speed"] == pytest.approx(rows["speed"][-1], rel=1e-12)
    assert _angle_diff_deg(math.degrees(tgt["heading"]), rows["heading_deg"][-1]) == pytest.approx(0.0, abs=1e-9)


def test_leaders_state_at_start():
    # hexagon: VL1 on the line from (0, 0), VL2 at b1 = 2 m, φ = 26.565°
    world = vigil.World.load(world_path("hexagon.toml"))
    sim = vigil.Simulation(world)
    st = sim.state()
    assert st["target"] is None
    lead = st["leaders"]
    assert set(lead) >= {"x1", "y1", "x2", "y2", "frame_angle"}
    phi = math.radians(26.565)
    assert lead["x1"] == pytest.approx(0.0, abs=1e-12)
    assert lead["y1"] == pytest.approx(0.0, abs=1e-12)
    assert lead["frame_angle"] == pytest.approx(phi, abs=1e-12)
    assert lead["x2"] == pytest.approx(2.0 * math.cos(phi), abs=1e-12)
    assert lead["y2"] == pytest.approx(2.0 * math.sin(phi), abs=1e-12)
    sim.run(100)  # 1 s along velocity (1, 0.5)
    lead = sim.state()["leaders"]
    assert lead["x1"] == pytest.approx(1.0, abs=1e-9)
    assert lead["y1"] == pytest.approx(0.5, abs=1e-9)


def test_time_and_steps_advance():
    world = vigil.World.load(world_path("hexagon.toml"))
    sim = vigil.Simulation(world)
    assert len(sim) == 6 == world.agents
    sim.step()
    assert sim.steps == 1
    assert sim.time == pytest.approx(world.dt)
    sim.run(9)
    assert sim.steps == 10
    assert sim.time == pytest.approx(10 * world.dt)
    assert isinstance(sim.steps, int) and isinstance(sim.time, float)


@pytest.mark.parametrize("plant", PLANTS)
def test_commands_are_applied(plant):
    world = vigil.World.load(world_path("hexagon.toml"))
    a = vigil.Simulation(world, plant=plant)
    b = vigil.Simulation(world, plant=plant)
    n = len(a)
    zeros = np.zeros((n, 2))
    for _ in range(50):
        a.step()
        b.step(zeros)
    sa, sb = a.state(), b.state()
    assert not np.array_equal(sa["x"], sb["x"]), "commands of zero moved the agents as the law does"
    # no turn and no acceleration from a standing turn rate of 0: headings kept
    st0 = vigil.Simulation(world, plant=plant).state()
    assert np.allclose(sb["theta"], st0["theta"], atol=1e-9)
    assert np.allclose(sb["v"], st0["v"], atol=1e-9)


@pytest.mark.parametrize("plant", PLANTS)
def test_array_like_commands(plant):
    """step() takes an ArrayLike: a list of (ω, u) pairs, or float32 / int
    arrays, act as the float64 array of the same values."""
    world = vigil.World.load(world_path("hexagon.toml"))
    n = world.agents
    ref = vigil.Simulation(world, plant=plant)
    sims = {
        "list": vigil.Simulation(world, plant=plant),
        "float32": vigil.Simulation(world, plant=plant),
        "int": vigil.Simulation(world, plant=plant),
        "fortran": vigil.Simulation(world, plant=plant),
    }
    cmd = np.tile([1.0, 2.0], (n, 1))
    forms = {
        "list": cmd.tolist(),
        "float32": cmd.astype(np.float32),
        "int": cmd.astype(np.int64),
        "fortran": np.asfortranarray(cmd),
    }
    failures = {}
    for _ in range(20):
        ref.step(cmd)
    for name, sim in sims.items():
        try:
            for _ in range(20):
                sim.step(forms[name])
        except Exception as e:  # noqa: BLE001
            failures[name] = f"{type(e).__name__}: {e}"
            continue
        if not np.array_equal(sim.state()["x"], ref.state()["x"]):
            failures[name] = "a different motion"
    assert not failures, f"step(commands) with array-likes of shape (N, 2): {failures}"


def _lone_agent_world():
    """hexagon.toml with one agent: nothing to run into, so nothing but the
    limits bounds its motion."""
    try:
        import tomllib
    except ModuleNotFoundError:  # Python < 3.11
        import tomli as tomllib

    with open(world_path("hexagon.toml"), "rb") as f:
        d = tomllib.load(f)
    d["formation"]["slots"] = [{"d": 4.0, "alpha_deg": 0.0}]
    return vigil.World.from_dict(d)


@pytest.mark.parametrize("plant", PLANTS)
def test_commands_go_through_the_limits(plant):
    world = _lone_agent_world()  # |ω| ≤ 180°/s, v ∈ [0.3, 3]
    sim = vigil.Simulation(world, plant=plant)
    n = len(sim)
    assert n == 1
    big = np.tile([1e3, 1e3], (n, 1))
    top_w = top_v = 0.0
    for _ in range(300):
        sim.step(big)
        st = sim.state()
        top_w = max(top_w, float(np.max(np.abs(st["omega"]))))
        top_v = max(top_v, float(np.max(st["v"])))
    assert top_w <= math.pi * (1 + 1e-9), top_w
    assert top_w == pytest.approx(math.pi, rel=1e-9), "ω never reached its bound"
    assert top_v <= 3.0 + 1e-9, top_v
    assert top_v == pytest.approx(3.0, rel=1e-9), "v never reached speed_max"
    low_v = 10.0
    for _ in range(300):
        sim.step(-big)
        st = sim.state()
        assert np.all(np.abs(st["omega"]) <= math.pi * (1 + 1e-9)), st["omega"]
        low_v = min(low_v, float(np.min(st["v"])))
    assert low_v >= 0.3 - 1e-9, low_v
    assert low_v == pytest.approx(0.3, rel=1e-9), "v never reached speed_min"


@pytest.mark.parametrize("bad", [(7, 2), (6, 3), (6,)])
def test_wrong_command_shape_is_an_exception(bad):
    sim = vigil.Simulation(vigil.World.load(world_path("hexagon.toml")))
    with pytest.raises(Exception) as e:
        sim.step(np.zeros(bad))
    assert "Panic" not in type(e.value).__name__
    assert sim.steps == 0, "a refused command must not advance the simulation"
    sim.step()  # still usable
    assert sim.steps == 1


def test_bad_plant_is_an_exception():
    with pytest.raises(Exception) as e:
        vigil.Simulation(vigil.World.load(world_path("hexagon.toml")), plant="quantum")
    assert "Panic" not in type(e.value).__name__


def test_summary_so_far_has_the_metric_keys():
    world = vigil.World.load(world_path("ring-paper.toml"))
    sim = vigil.Simulation(world)
    sim.run(500)
    s = sim.summary()
    ref = vigil.run(world, duration=5.0, trajectory=False).summary
    assert set(s) - TIMING_KEYS == set(ref) - TIMING_KEYS - META_KEYS
    assert s["steps"] == 500
    assert strip_timing(_metrics(s)) == strip_timing(_metrics(ref))


@pytest.mark.parametrize("plant", PLANTS)
def test_a_failed_agent_cannot_be_driven(plant):
    """agent_fail: "its actuators stop for good: it coasts" — commands from
    Python must not move it either (as on the law's path)."""
    world = _world("ring-fault-hold.toml", {"world.duration": 70.0, "world.settle_time": 30.0})
    law = vigil.Simulation(world, plant=plant)
    mine = vigil.Simulation(world, plant=plant)
    law.run(6050)  # agent 2 failed at 60 s
    mine.run(6050)
    for _ in range(100):
        c = mine.law_commands()
        c[2] = [1.0, 3.0]  # try to turn and speed up the failed agent
        law.step()
        mine.step(c)
    a, b = law.state(), mine.state()
    assert a["v"][2] < 1.0, a["v"][2]
    assert b["v"][2] == pytest.approx(a["v"][2], abs=1e-9), (
        f"{plant}: the failed agent 2 was driven by step(commands): speed {b['v'][2]!r} "
        f"(coasting under the law: {a['v'][2]!r}), omega {b['omega'][2]!r}"
    )
    assert b["omega"][2] == pytest.approx(0.0, abs=1e-9)
