"""NumPy dtypes and shapes as __init__.pyi documents them, and arrays that
own their buffers (no view of another NumPy array: no copy made twice)."""

from __future__ import annotations

import os
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.dirname(__file__))
from conftest import world_path  # noqa: E402

import vigil  # noqa: E402

AGENT_DTYPES = {
    "t": np.float64,
    "x": np.float64,
    "y": np.float64,
    "heading_deg": np.float64,
    "speed": np.float64,
    "turn_rate_deg_s": np.float64,
    "accel": np.float64,
    "e_dist": np.float64,
    "e_angle_deg": np.float64,
    "agent": np.int64,
    "sees_target": np.bool_,
    "position_sigma": np.float64,
    "estimate_error": np.float64,
    "filtered": np.uint8,
}
POINT_KEYS = ("t", "x", "y", "heading_deg", "speed", "turn_rate_deg_s")


def assert_owns(a, what):
    """The array holds its own buffer: it owns its data, or its base is the
    Rust buffer's owner (not an ndarray), or it is a reshape of such an
    array of the same size. Not a view into a larger array (a column of a
    table, a slice), which would keep the whole of it alive."""
    assert isinstance(a, np.ndarray), f"{what}: {type(a)} is not an ndarray"
    assert a.flags.c_contiguous, f"{what}: not contiguous (a strided view?)"
    root = a
    while isinstance(root.base, np.ndarray):
        root = root.base
    assert root.size == a.size and root.nbytes == a.nbytes, (
        f"{what}: a view of a larger array ({root.shape} {root.dtype}, owndata "
        f"{root.flags.owndata}) holding {a.shape} {a.dtype}"
    )


@pytest.fixture(scope="module")
def runs():
    out = {}
    for name, dur in (("hexagon.toml", 5.0), ("ring-paper-tracked.toml", 5.0), ("crossing.toml", 5.0), ("ring-paper-radio.toml", 5.0)):
        out[name] = vigil.run(vigil.World.load(world_path(name)), duration=dur)
    return out


@pytest.mark.parametrize(
    "name,extra,absent",
    [
        ("hexagon.toml", set(), {"sees_target", "position_sigma", "filtered", "estimate_error"}),
        ("ring-paper-tracked.toml", {"sees_target", "position_sigma"}, {"filtered", "estimate_error"}),
        ("crossing.toml", {"filtered"}, {"sees_target", "position_sigma", "estimate_error"}),
        ("ring-paper-radio.toml", {"sees_target", "position_sigma", "estimate_error"}, {"filtered"}),
    ],
)
def test_trajectory_dtypes_and_shapes(runs, name, extra, absent):
    traj = runs[name].trajectory
    assert isinstance(traj, dict)
    base = {"t", "x", "y", "heading_deg", "speed", "turn_rate_deg_s", "accel", "e_dist", "e_angle_deg", "agent"}
    assert set(traj) == base | extra | {"target", "estimate"}, sorted(traj)
    for k in absent:
        assert k not in traj
    n = None
    for k, v in traj.items():
        if k in ("target", "estimate"):
            continue
        assert isinstance(v, np.ndarray), f"{name}: {k} is {type(v)}"
        assert v.dtype == AGENT_DTYPES[k], f"{name}: {k} dtype {v.dtype}, documented {np.dtype(AGENT_DTYPES[k])}"
        assert v.ndim == 1, f"{name}: {k} has shape {v.shape}"
        n = len(v) if n is None else n
        assert len(v) == n, f"{name}: {k} length {len(v)} != {n}"
        assert_owns(v, f"{name}: trajectory[{k!r}]")
    agents = runs[name].summary["agents"]
    assert n % agents == 0
    assert np.array_equal(traj["agent"][:agents], np.arange(agents))


def test_target_and_estimate_dicts(runs):
    hex_traj = runs["hexagon.toml"].trajectory
    assert hex_traj["target"] is None and hex_traj["estimate"] is None
    crossing = runs["crossing.toml"].trajectory
    assert crossing["target"] is None and crossing["estimate"] is None
    traj = runs["ring-paper-tracked.toml"].trajectory
    agents = runs["ring-paper-tracked.toml"].summary["agents"]
    times = len(traj["x"]) // agents
    for which, keys in (("target", POINT_KEYS), ("estimate", POINT_KEYS + ("position_sigma",))):
        d = traj[which]
        assert isinstance(d, dict)
        for k in keys:
            v = d[k]
            assert isinstance(v, np.ndarray) and v.dtype == np.float64 and v.shape == (times,), (
                f"{which}[{k!r}]: {type(v)} {getattr(v, 'dtype', None)} {getattr(v, 'shape', None)}"
            )
            assert_owns(v, f"{which}[{k!r}]")
        assert np.array_equal(d["t"], traj["t"][::agents])
    assert np.all(traj["estimate"]["position_sigma"] > 0)


def test_sees_target_is_bool_and_varies(runs):
    s = runs["ring-paper-tracked.toml"].trajectory["sees_target"]
    assert s.dtype == np.bool_
    assert s.any() and not s.all()


def test_filtered_codes(runs):
    f = runs["crossing.toml"].trajectory["filtered"]
    assert f.dtype == np.uint8
    assert set(np.unique(f)) <= {0, 1, 2}


def test_trajectory_arrays_are_not_shared_between_runs():
    w = vigil.World.load(world_path("hexagon.toml"))
    a = vigil.run(w, duration=2.0).trajectory
    b = vigil.run(w, duration=2.0).trajectory
    assert not np.shares_memory(a["x"], b["x"])


def test_state_dtypes_shapes_and_ownership():
    w = vigil.World.load(world_path("ring-paper.toml"))
    sim = vigil.Simulation(w)
    n = len(sim)
    assert n == 6
    s1 = sim.state()
    s2 = sim.state()
    for k in ("x", "y", "theta", "v", "omega"):
        a, b = s1[k], s2[k]
        assert isinstance(a, np.ndarray), f"state[{k!r}] is {type(a)}"
        assert a.dtype == np.float64 and a.shape == (n,), f"state[{k!r}]: {a.dtype} {a.shape}"
        assert_owns(a, f"state()[{k!r}]")
        assert a is not b and not np.shares_memory(a, b), f"two state() calls share {k!r}"
    # distinct arrays within one call too
    for i, k in enumerate(("x", "y", "theta", "v", "omega")):
        for k2 in ("x", "y", "theta", "v", "omega")[i + 1 :]:
            assert not np.shares_memory(s1[k], s2[k2])
    # a user's changes to a returned array do not reach the simulation
    x0 = s1["x"].copy()
    if s1["x"].flags.writeable:
        s1["x"][:] = 1e6
    assert np.array_equal(sim.state()["x"], x0)
    tgt, lead = s1["target"], s1["leaders"]
    assert set(tgt) >= {"x", "y", "heading", "speed"}
    assert set(lead) >= {"x1", "y1", "x2", "y2", "frame_angle"}
    for v in list(tgt.values()) + list(lead.values()):
        assert isinstance(v, float), type(v)


@pytest.mark.parametrize("plant", ["physics", "kinematic"])
def test_law_commands_dtype_shape_ownership(plant):
    w = vigil.World.load(world_path("swarm-1000.toml"))
    sim = vigil.Simulation(w, plant=plant)
    c1 = sim.law_commands()
    c2 = sim.law_commands()
    assert isinstance(c1, np.ndarray)
    assert c1.dtype == np.float64 and c1.shape == (1000, 2), (c1.dtype, c1.shape)
    assert_owns(c1, "law_commands()")
    assert not isinstance(c1.base, np.ndarray), "law_commands() is a reshaped view of a flat array"
    assert c1 is not c2 and not np.shares_memory(c1, c2)
    assert np.array_equal(c1, c2), "law_commands() changed without a step"
    assert np.all(np.isfinite(c1))
    # C order: row i is agent i's (ω, u)
    assert c1.flags.c_contiguous


def test_sweep_columns_are_arrays(tmp_path):
    f = tmp_path / "s.toml"
    f.write_text(
        f'base = "{world_path("hexagon.toml")}"\nseeds = 2\n'
        '[[axis]]\nkey = "formation.b1"\nvalues = [2.0, 2.5]\n'
    )
    res = vigil.sweep(str(f), jobs=1)
    if isinstance(res, dict):
        for k, v in res.items():
            assert isinstance(v, np.ndarray) and v.ndim == 1 and len(v) == 4, (k, type(v))
    else:
        assert len(res) == 4
