"""vigil.run against `vigil run`: the same summary (timing keys aside) and
the same trajectory values as trajectory.csv, on every shipped world.

Every shipped world is fast in full (the slowest, swarm-1000.toml, takes
about 0.5 s on the CLI; the 260 s fault worlds 0.15 s), so the physics
plant runs every world at its full length; the kinematic plant and the
`seed=` / `duration=` overrides run on a few."""

from __future__ import annotations

import json
import os
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.dirname(__file__))
from conftest import (  # noqa: E402
    LARGE_WORLDS,
    META_KEYS,
    TIMING_KEYS,
    assert_trajectory_equal,
    shipped_worlds,
    strip_timing,
    world_path,
)

import vigil  # noqa: E402

# 100,000 agents are run here only shortly, on the kinematic plant.
WORLDS = [w for w in shipped_worlds() if w not in LARGE_WORLDS]

# A few worlds on the kinematic plant: no target, a target with tracking,
# the safety filter, events.
KINEMATIC = ["hexagon.toml", "ring-paper.toml", "ring-naive-tracked.toml", "crossing.toml", "ring-fault-hold.toml"]

# (world, seed, duration): the CLI's --seed / --duration against run(seed=, duration=).
OVERRIDES = [
    ("ring-paper.toml", None, 20.0),  # below settle_time: settled metrics null
    ("ring-paper.toml", 7, 50.0),
    ("skid.toml", 3, 20.0),
    ("swarm-1000.toml", None, 4.0),
    ("obstacles-safe.toml", 11, None),
    ("ring-paper-tracked.toml", 2, 40.0),
    ("ring-fault-respace.toml", None, 80.0),
]


def test_shipped_worlds_exist():
    assert len(WORLDS) >= 10, WORLDS


def _compare(cli, name, plant="physics", seed=None, duration=None):
    path = world_path(name)
    label = f"{name} [{plant}, seed={seed}, duration={duration}]"
    run = vigil.run(vigil.World.load(path), plant=plant, seed=seed, duration=duration)
    want_json = cli.run_json(path, plant=plant, seed=seed, duration=duration)
    summary, traj, _ = cli.run(path, plant=plant, seed=seed, duration=duration)

    got = run.summary
    assert isinstance(got, dict)
    for k in TIMING_KEYS:
        assert k in got, f"{label}: summary lacks timing key {k!r}"
    assert set(got) == set(want_json), (
        f"{label}: summary keys differ: only in package {sorted(set(got) - set(want_json))}, "
        f"only in CLI {sorted(set(want_json) - set(got))}"
    )
    g, w = strip_timing(got), strip_timing(want_json)
    diff = {k: (g[k], w[k]) for k in w if g[k] != w[k]}
    assert not diff, f"{label}: summary differs from `vigil run --json` (package, CLI): {diff}"
    # summary.json of --out is the same summary
    assert strip_timing(summary) == w, f"{label}: CLI's summary.json and --json differ"
    assert_trajectory_equal(run.trajectory, traj, label)


@pytest.mark.parametrize("name", WORLDS)
def test_run_matches_cli_physics(cli, name):
    _compare(cli, name)


@pytest.mark.parametrize("name", KINEMATIC)
def test_run_matches_cli_kinematic(cli, name):
    _compare(cli, name, plant="kinematic")


def test_the_100k_swarm_matches_cli_on_the_kinematic_plant(cli):
    _compare(cli, "swarm-100k.toml", plant="kinematic", duration=0.1)


@pytest.mark.parametrize("name,seed,duration", OVERRIDES)
def test_run_overrides_match_cli(cli, name, seed, duration):
    _compare(cli, name, seed=seed, duration=duration)


def test_shortened_run_has_null_settled_metrics():
    run = vigil.run(vigil.World.load(world_path("ring-paper.toml")), duration=20.0, trajectory=False)
    s = run.summary
    assert s["coverage_settled"] is None
    assert s["steps"] == 2000
    assert s["plant"] == "physics"
    # an [expect] not met is in the summary, not an exception
    assert any(not e["met"] for e in s["expectations"])


def test_plant_recorded_in_summary():
    w = vigil.World.load(world_path("hexagon.toml"))
    assert vigil.run(w, plant="kinematic", trajectory=False).summary["plant"] == "kinematic"
    assert vigil.run(w, trajectory=False).summary["plant"] == "physics"


def test_trajectory_false_gives_none_and_same_summary():
    w = vigil.World.load(world_path("ring-naive.toml"))
    a = vigil.run(w)
    b = vigil.run(w, trajectory=False)
    assert b.trajectory is None
    assert strip_timing(a.summary) == strip_timing(b.summary)


def test_runs_are_deterministic():
    w = vigil.World.load(world_path("skid.toml"))
    a = vigil.run(w, duration=30.0)
    b = vigil.run(w, duration=30.0)
    assert strip_timing(a.summary) == strip_timing(b.summary)
    for k in ("x", "y", "speed", "heading_deg"):
        assert np.array_equal(a.trajectory[k], b.trajectory[k])


def test_world_from_text_runs_like_the_file(cli):
    path = world_path("ring-paper.toml")
    with open(path) as f:
        text = f.read()
    run = vigil.run(vigil.World.from_toml(text), duration=40.0)
    want = cli.run_json(path, duration=40.0)
    assert strip_timing(run.summary) == strip_timing(want)


def test_write_gives_the_cli_files(cli, tmp_path):
    path = world_path("ring-paper-tracked.toml")
    run = vigil.run(vigil.World.load(path), duration=30.0)
    summary, _, cli_out = cli.run(path, duration=30.0)
    out = tmp_path / "out"
    out.mkdir()
    run.write(str(out))
    names = {p.name for p in out.iterdir() if not p.name.startswith(".")}
    assert {"trajectory.csv", "plot.svg", "summary.json"} <= names, names
    assert (out / "trajectory.csv").read_bytes() == (cli_out / "trajectory.csv").read_bytes(), (
        "run.write's trajectory.csv is not byte-identical to the CLI's"
    )
    written = json.loads((out / "summary.json").read_text())
    assert strip_timing(written) == strip_timing(summary)
    assert strip_timing(written) == strip_timing(run.summary)
    svg = (out / "plot.svg").read_text()
    assert svg == run.figure_svg()
    assert svg == (cli_out / "plot.svg").read_text(), "plot.svg differs from the CLI's"
    page = (out / "replay.html").read_text()
    assert page == run.replay_html()
    assert page == (cli_out / "replay.html").read_text(), "replay.html differs from the CLI's"


def test_write_refuses_a_blocked_folder_and_keeps_the_previous_set(tmp_path):
    run = vigil.run(vigil.World.load(world_path("hexagon.toml")), duration=5.0)
    out = tmp_path / "out"
    run.write(str(out))
    before = (out / "trajectory.csv").read_bytes()
    (out / "plot.svg").unlink()
    (out / "plot.svg" / "inside").mkdir(parents=True)
    other = vigil.run(vigil.World.load(world_path("hexagon.toml")), seed=7, duration=5.0)
    with pytest.raises(vigil.RunError, match="plot.svg is in the way"):
        other.write(str(out))
    assert (out / "trajectory.csv").read_bytes() == before, "trajectory.csv was replaced"
    assert not [p.name for p in out.iterdir() if "tmp" in p.name], "temporary files left"
    with pytest.raises(vigil.RunError, match="not a folder"):
        other.write(str(out / "summary.json"))


def test_figure_svg_is_svg():
    run = vigil.run(vigil.World.load(world_path("hexagon.toml")))
    svg = run.figure_svg()
    assert isinstance(svg, str)
    assert "<svg" in svg and svg.rstrip().endswith("</svg>")


def test_bad_plant_is_an_exception_not_a_panic():
    w = vigil.World.load(world_path("hexagon.toml"))
    with pytest.raises(Exception) as e:
        vigil.run(w, plant="quantum")
    assert "Panic" not in type(e.value).__name__


def test_to_pandas():
    pd = pytest.importorskip("pandas")
    run = vigil.run(vigil.World.load(world_path("ring-paper.toml")), duration=10.0)
    df = run.to_pandas()
    assert isinstance(df, pd.DataFrame)
    traj = run.trajectory
    assert len(df) == len(traj["x"])
    for col in ("t", "agent", "x", "y", "heading_deg", "speed", "sees_target"):
        assert col in df.columns, col
        assert np.array_equal(df[col].to_numpy(), traj[col]), col


def test_summary_metric_keys_documented():
    s = vigil.run(vigil.World.load(world_path("hexagon.toml")), trajectory=False).summary
    for k in META_KEYS | TIMING_KEYS | {"coverage", "converged_at_s", "steps", "agents"}:
        assert k in s, k
