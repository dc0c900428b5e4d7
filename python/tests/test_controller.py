"""Controllers of your own (issue 27): ``Simulation(…, trajectory=True)``
records like ``vigil.run`` and ``result()`` writes the CLI's files byte for
byte; a Python controller runs at the law's place in the pipeline, gives
the Rust example's controller's trajectory bit for bit, and says so in the
summary; its errors stop the run and reach the caller."""

from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, os.path.dirname(__file__))
from conftest import REPO, TIMING_KEYS, _find_binary, world_path  # noqa: E402

import vigil  # noqa: E402

PLANTS = ["physics", "kinematic"]
FILES = ["trajectory.csv", "plot.svg", "replay.html"]


def _same_files(a: Path, b: Path, label: str) -> None:
    import json

    for name in FILES:
        assert (a / name).read_bytes() == (b / name).read_bytes(), f"{label}: {name} differs"
    sa, sb = json.loads((a / "summary.json").read_text()), json.loads((b / "summary.json").read_text())
    strip = lambda s: {k: v for k, v in s.items() if k not in TIMING_KEYS}  # noqa: E731
    assert strip(sa) == strip(sb), f"{label}: summary.json differs"
    # The same keys in the same order, so the same text but for the timing.
    assert list(sa) == list(sb)


@pytest.mark.parametrize("plant", PLANTS)
@pytest.mark.parametrize(
    "world,duration", [("hexagon.toml", None), ("ring-paper.toml", 12.0), ("crossing.toml", 12.0)]
)
def test_a_simulation_stepped_by_the_law_writes_the_clis_files(cli, tmp_path, world, duration, plant):
    path = world_path(world)
    w = vigil.World.load(path)
    if duration is not None:
        w = w.with_values({"world.duration": duration, "world.settle_time": duration / 2})
        path = str(tmp_path / world)
        Path(path).write_text(w.to_toml())
    _, _, out = cli.run(path, plant)
    steps = round(w.duration / w.dt)
    # Three ways to step it: the law's commands passed back, step(), run(k).
    for how in ["commands", "step", "run"]:
        sim = vigil.Simulation(w, plant, trajectory=True)
        if how == "commands":
            for _ in range(steps):
                sim.step(sim.law_commands())
        elif how == "step":
            for _ in range(steps):
                sim.step()
        else:
            sim.run(steps // 2)
            sim.step()
            sim.run(steps - steps // 2 - 1)
        run = sim.result()
        assert run.summary["controller"] == "law"
        mine = tmp_path / f"{how}-{plant}"
        run.write(str(mine))
        _same_files(mine, out, f"{world} {plant} {how}")


def test_result_ends_the_simulation_and_keeps_a_short_run_whole(tmp_path):
    w = vigil.World.load(world_path("hexagon.toml"))
    sim = vigil.Simulation(w, "kinematic", trajectory=True)
    sim.run(1234)  # hexagon records every 10th step: 1234 is not one of them
    run = sim.result()
    t = run.trajectory["t"]
    assert t[-1] == pytest.approx(12.34)
    assert run.summary["controller"] == "law"
    with pytest.raises(vigil.RunError, match="ended"):
        sim.step()
    with pytest.raises(vigil.RunError, match="ended"):
        sim.result()
    # Without trajectory=True: the summary, no files to write.
    sim = vigil.Simulation(w, "kinematic")
    sim.run(100)
    run = sim.result()
    assert run.trajectory is None
    with pytest.raises(vigil.RunError, match="trajectory=True"):
        run.write(str(tmp_path / "none"))


def test_commands_not_the_laws_make_a_python_run_and_are_recorded():
    w = vigil.World.load(world_path("hexagon.toml"))
    for plant in PLANTS:
        sim = vigil.Simulation(w, plant, trajectory=True)
        sim.step(sim.law_commands())
        # ω 0.5 rad/s, u 0.25 m/s² for everyone: within hexagon's limits.
        for _ in range(199):
            sim.step(np.tile([0.5, 0.25], (len(sim), 1)))
        run = sim.result()
        assert run.summary["controller"] == "python"
        tr = run.trajectory
        last = tr["t"] == tr["t"][-1]
        assert np.allclose(tr["turn_rate_deg_s"][last], math.degrees(0.5), atol=1e-9)
        assert np.allclose(tr["accel"][last], 0.25, atol=1e-9)
        assert _replay_data(run)["controller"] == "python"


def _replay_data(run) -> dict:
    import json

    page = run.replay_html()
    start = page.index('<script type="application/json" id="vigil-data">') + len(
        '<script type="application/json" id="vigil-data">'
    )
    return json.loads(page[start : page.index("</script>", start)])


def test_a_views_hold_is_the_controllers_period_on_both_plants():
    # ring-paper-real: a 0.05 s period; at dt 0.02 it is 3 steps (0.06 s).
    w = vigil.World.load(world_path("ring-paper-real.toml"))
    for dt, hold in [(0.01, 0.05), (0.025, 0.05)]:
        v = w.with_values({"world.dt": dt})
        for plant in PLANTS:
            assert vigil.Simulation(v, plant).view()["hold"] == pytest.approx(hold), (dt, plant)


def test_a_laws_replay_names_no_controller():
    w = vigil.World.load(world_path("hexagon.toml")).with_values({"world.duration": 1.0, "world.settle_time": 0.5})
    assert "controller" not in _replay_data(vigil.run(w, "kinematic"))
    assert _replay_data(vigil.run(w, "kinematic", controller=proportional))["controller"] == "python"


# The Rust example's controller (examples/own_controller.rs), in Python.
LOOKAHEAD, TURN_GAIN, SPEED_GAIN, GAP_GAIN = 1.0, 2.0, 1.5, 0.5


def proportional(view):
    ex, ey = view["slot_x"] - view["x"], view["slot_y"] - view["y"]
    ax, ay = ex + LOOKAHEAD * view["slot_vx"], ey + LOOKAHEAD * view["slot_vy"]
    th = view["theta"]
    turn = np.arctan2(ay, ax) - th
    bearing = np.arctan2(np.sin(turn), np.cos(turn))
    slot_speed = np.sqrt(view["slot_vx"] * view["slot_vx"] + view["slot_vy"] * view["slot_vy"])
    along = ex * np.cos(th) + ey * np.sin(th)
    return np.stack([TURN_GAIN * bearing, SPEED_GAIN * (slot_speed + GAP_GAIN * along - view["v"])], axis=1)


def _example_binary() -> Path:
    binary = _find_binary().parent / "examples" / "own_controller"
    if not binary.exists():
        subprocess.run(["cargo", "build", "--release", "--example", "own_controller"], cwd=REPO, check=True)
    return binary


@pytest.mark.parametrize("plant", PLANTS)
def test_the_same_controller_in_rust_and_python_gives_the_same_trajectory(tmp_path, plant):
    rust = tmp_path / "rust"
    args = [str(_example_binary()), world_path("hexagon.toml"), str(rust)]
    subprocess.run(args + (["--kinematic"] if plant == "kinematic" else []), check=True, capture_output=True)
    w = vigil.World.load(world_path("hexagon.toml"))
    run = vigil.run(w, plant, controller=proportional)
    assert run.summary["controller"] == "python"
    mine = tmp_path / "python"
    run.write(str(mine))
    assert (mine / "trajectory.csv").read_bytes() == (rust / "trajectory.csv").read_bytes()
    # And through a Simulation, stepped by the same controller.
    sim = vigil.Simulation(w, plant, trajectory=True, controller=proportional)
    sim.run(round(w.duration / w.dt))
    again = tmp_path / "simulation"
    sim.result().write(str(again))
    assert (again / "trajectory.csv").read_bytes() == (rust / "trajectory.csv").read_bytes()


class Counting:
    """A controller object: reset(world, seed) then a call per tick."""

    def __init__(self):
        self.resets = []
        self.calls = 0
        self.views = []

    def reset(self, world, seed):
        self.resets.append((world.name, seed))

    def __call__(self, view):
        self.calls += 1
        if len(self.views) < 2:
            self.views.append(view)
        return np.zeros((len(view["x"]), 2))


def test_a_controller_object_is_reset_and_called_once_per_tick():
    # ring-paper-real: the controller runs every 0.05 s (5 steps of 0.01 s).
    w = vigil.World.load(world_path("ring-paper-real.toml"))
    c = Counting()
    vigil.run(w, "kinematic", duration=1.0, controller=c, trajectory=False)
    assert c.resets == [(w.name, w.check()["seed"])]
    assert c.calls == 20
    first, second = c.views
    assert second["time"] - first["time"] == pytest.approx(0.05)
    assert first["hold"] == pytest.approx(0.05)
    n = w.agents
    for key in ["x", "y", "theta", "v", "omega", "slot_x", "slot_y", "slot_vx", "slot_vy"]:
        assert first[key].shape == (n,) and first[key].dtype == np.float64, key
    assert first["alive"].dtype == np.bool_
    assert first["target"] is not None and set(first["target"]) >= {"x", "y", "vx", "vy", "heading", "speed"}
    assert len(first["neighbours"]) == n
    r = first["sensing_range"]
    for i, near in enumerate(first["neighbours"]):
        d = np.hypot(first["x"] - first["x"][i], first["y"] - first["y"][i])
        expected = [j for j in range(n) if j != i and d[j] <= r]
        assert list(near) == expected


def test_a_controllers_errors_stop_the_run_and_reach_the_caller():
    w = vigil.World.load(world_path("hexagon.toml")).with_values({"world.duration": 2.0, "world.settle_time": 1.0})

    def raises(view):
        if view["time"] > 0.5:
            raise KeyError("my controller broke")
        return np.zeros((len(view["x"]), 2))

    with pytest.raises(KeyError, match="my controller broke"):
        vigil.run(w, "kinematic", controller=raises)
    sim = vigil.Simulation(w, "physics", controller=raises)
    with pytest.raises(KeyError, match="my controller broke"):
        sim.run(200)
    assert 0.5 < sim.time <= 0.52
    with pytest.raises(ValueError, match=r"expected an \(6, 2\) array"):
        vigil.run(w, "kinematic", controller=lambda view: np.zeros((3, 2)))
    with pytest.raises(ValueError, match="finite"):
        vigil.run(w, "kinematic", controller=lambda view: np.full((6, 2), np.nan))
    with pytest.raises(TypeError, match="callable"):
        vigil.run(w, "kinematic", controller=42)
