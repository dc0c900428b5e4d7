"""vigil.plan against `vigil plan --json`, vigil.sweep against `vigil sweep`."""

from __future__ import annotations

import csv
import math
import os
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.dirname(__file__))
from conftest import shipped_worlds, world_path  # noqa: E402

import vigil  # noqa: E402

SENSOR_WORLDS = [n for n in shipped_worlds() if n.startswith(("ring", "skid"))]


def test_plan_ring_paper(cli):
    path = world_path("ring-paper.toml")
    got = vigil.plan(vigil.World.load(path))
    assert got == cli.json("plan", path, "--json")
    assert got["paper"] == 6 and got["naive"] == 4


@pytest.mark.parametrize("name", SENSOR_WORLDS)
def test_plan_every_sensor_world(cli, name):
    path = world_path(name)
    assert vigil.plan(vigil.World.load(path)) == cli.json("plan", path, "--json")


FLAG_SETS = [
    dict(fov_deg=90.0, speed_min=1.0, speed_max=2.0),
    dict(fov_deg=60.0, speed_min=0.5, speed_max=2.0, axis_deg=45.0),
    dict(fov_deg=90.0, speed_min=1.0, speed_max=2.0, radius=5.0, spin_deg_s=-4.5, target_speed=1.4),
    dict(fov_deg=120.0, speed_min=0.2, speed_max=1.0, radius=3.0, spin_deg_s=2.0, target_speed=0.5),
]


@pytest.mark.parametrize("flags", FLAG_SETS, ids=lambda f: ",".join(f"{k}={v}" for k, v in f.items()))
def test_plan_from_flags(cli, flags):
    args = []
    for k, v in flags.items():
        args += ["--" + k.replace("_", "-"), repr(v)]
    assert vigil.plan(**flags) == cli.json("plan", *args, "--json")


def test_plan_bad_flag_raises_value_error():
    with pytest.raises(ValueError) as e:
        vigil.plan(fov_deg=400.0, speed_min=1.0, speed_max=2.0)
    assert "fov_deg" in str(e.value)


def test_plan_world_without_sensor_raises():
    with pytest.raises(ValueError) as e:
        vigil.plan(vigil.World.load(world_path("hexagon.toml")))
    assert "sensor" in str(e.value)


# --- sweep ---------------------------------------------------------------------------


def _study(tmp_path):
    f = tmp_path / "tiny.toml"
    f.write_text(
        f'base = "{world_path("hexagon.toml")}"\n'
        "seeds = 2\n"
        "[[axis]]\n"
        'key = "world.duration"\n'
        "values = [22.0, 25.0]\n"
    )
    return f


def _columns(result):
    """The sweep's result as {column: 1-D numpy array} (dict or DataFrame)."""
    if isinstance(result, dict):
        return {k: np.asarray(v) for k, v in result.items()}
    assert hasattr(result, "columns"), type(result)  # a pandas DataFrame
    return {c: result[c].to_numpy() for c in result.columns}


def _read_runs_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return rows


def test_sweep_tiny_study(cli, tmp_path):
    study = _study(tmp_path)
    out = tmp_path / "py-out"
    res = _columns(vigil.sweep(str(study), out=str(out), jobs=2))
    assert (out / "runs.csv").exists()
    cli_out = tmp_path / "cli-out"
    cli.call("sweep", str(study), "--out", str(cli_out), "--quiet")
    # the package writes the CLI's files
    assert (out / "runs.csv").read_bytes() == (cli_out / "runs.csv").read_bytes()
    assert (out / "aggregate.csv").read_bytes() == (cli_out / "aggregate.csv").read_bytes()

    rows = _read_runs_csv(cli_out / "runs.csv")
    assert len(rows) == 4
    assert set(res) == set(rows[0]), (sorted(res), sorted(rows[0]))
    for col in res:
        assert len(res[col]) == 4, col
    assert [int(v) for v in res["index"]] == [0, 1, 2, 3]
    assert [int(v) for v in res["seed"]] == [2, 3, 2, 3]
    assert [float(v) for v in res["world.duration"]] == [22.0, 22.0, 25.0, 25.0]
    assert [str(v) for v in res["status"]] == ["ok"] * 4
    for col in ("converged_at_s", "distance_error_max", "min_separation", "contacts", "steps", "agents"):
        want = [float(r[col]) for r in rows]
        got = [float(v) for v in res[col]]
        assert got == want, col
    for col in ("coverage", "coverage_settled"):  # no target: null
        assert all(v is None or (isinstance(v, float) and math.isnan(v)) or v == "" for v in res[col]), res[col]


def test_sweep_values_equal_runs(tmp_path):
    # run i: point i // seeds, seed base + i % seeds (hexagon's seed is 2)
    res = _columns(vigil.sweep(str(_study(tmp_path)), jobs=1))
    assert len(res["index"]) == 4
    w = vigil.World.load(world_path("hexagon.toml"))
    r = vigil.run(w, seed=3, duration=25.0, trajectory=False).summary
    assert float(res["distance_error_max"][3]) == r["distance_error_max"]
    assert float(res["min_separation"][3]) == r["min_separation"]


def test_sweep_bad_study_raises(tmp_path):
    f = tmp_path / "bad.toml"
    f.write_text(f'base = "{world_path("hexagon.toml")}"\nseeds = 2\nbogus = 1\n')
    with pytest.raises(vigil.WorldError) as e:
        vigil.sweep(str(f), out=str(tmp_path / "o"))
    assert e.value.line == 3


def test_plan_without_world_or_flags_raises():
    # the CLI needs --fov-deg, --speed-min and --speed-max without a world (exit 2)
    with pytest.raises((ValueError, TypeError)) as e:
        vigil.plan()
    assert "Panic" not in type(e.value).__name__


def test_plan_refuses_a_world_with_values():
    w = vigil.World.load(world_path("ring-paper.toml"))
    with pytest.raises(ValueError, match="not both .*fov_deg, speed_max"):
        vigil.plan(w, fov_deg=90, speed_max=2)
