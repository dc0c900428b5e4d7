"""Shared fixtures for the vigil Python package's tests.

Every test compares the package with the real command line (the `vigil`
binary built from the same repository): the package promises the CLI's
values exactly, so numbers are compared for equality, never within a
tolerance (except where a value is converted, e.g. radians to degrees).

The binary is `target/release/vigil` at the repository root (or `$VIGIL_BIN`);
it is built with `cargo build --release` when missing.
"""

from __future__ import annotations

import csv
import json
import os
import re
import subprocess
import sys
from pathlib import Path
from typing import Any, Optional

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]

# Run from python/ (`python -m pytest tests`), the source folder python/vigil
# (no compiled extension in it unless built in place) would shadow the
# installed package: take python/ off the path in that case.
_SRC = REPO / "python"
if not any((_SRC / "vigil").glob("_vigil*")):
    sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != _SRC]
WORLDS = REPO / "worlds"
BAD_WORLDS = REPO / "tests" / "bad-worlds"
STUDIES = REPO / "studies"

#: Keys of summary.json that measure the machine, not the run.
TIMING_KEYS = frozenset({"wall_s", "agent_steps_per_s"})
#: Keys of summary.json that are not metrics (Simulation.summary() has none).
META_KEYS = frozenset({"version", "plant", "controller", "expectations", "scenario"})

#: Columns of trajectory.csv that are floats in every agent row.
FLOAT_COLUMNS = (
    "t",
    "x",
    "y",
    "heading_deg",
    "speed",
    "turn_rate_deg_s",
    "accel",
    "e_dist",
    "e_angle_deg",
)
#: Columns of the target's and the estimate's rows the package documents.
POINT_COLUMNS = ("t", "x", "y", "heading_deg", "speed", "turn_rate_deg_s")

#: `vigil: FILE:LINE:COL: `KEY`: MESSAGE` (key and position optional).
ERROR_LINE = re.compile(
    r"^vigil: (?P<path>.+?)(?::(?P<line>\d+):(?P<column>\d+))?: "
    r"(?:`(?P<key>[^`]*)`: )?(?P<message>.*)$"
)


def world_path(name: str) -> str:
    return str(WORLDS / name)


#: Shipped worlds too large to run whole in the suite (100,000 agents): they
#: are run shortly, on the kinematic plant.
LARGE_WORLDS = frozenset({"swarm-100k.toml"})


def shipped_worlds() -> list[str]:
    return sorted(p.name for p in WORLDS.glob("*.toml"))


def strip_timing(summary: dict[str, Any]) -> dict[str, Any]:
    return {k: v for k, v in summary.items() if k not in TIMING_KEYS}


def _cell_float(s: str) -> float:
    return float(s) if s != "" else float("nan")


class Trajectory:
    """trajectory.csv parsed: agent rows, target rows, estimate rows, as the
    CSV's text (columns of str), converted on demand."""

    def __init__(self, path: Path):
        with open(path, newline="") as f:
            rows = list(csv.reader(f))
        self.header = rows[0]
        agents: list[list[str]] = []
        target: list[list[str]] = []
        estimate: list[list[str]] = []
        for r in rows[1:]:
            assert len(r) == len(self.header), f"{path}: ragged row {r}"
            if r[1] == "target":
                target.append(r)
            elif r[1] == "estimate":
                estimate.append(r)
            else:
                agents.append(r)
        self._agents = self._columns(agents)
        self._target = self._columns(target) if target else None
        self._estimate = self._columns(estimate) if estimate else None
        self.rows = len(agents)

    def _columns(self, rows: list[list[str]]) -> dict[str, list[str]]:
        return {h: [r[i] for r in rows] for i, h in enumerate(self.header)}

    def text(self, column: str) -> list[str]:
        return self._agents[column]

    def floats(self, column: str, rows: Optional[dict] = None) -> np.ndarray:
        src = self._agents if rows is None else rows
        return np.array([_cell_float(s) for s in src[column]], dtype=np.float64)

    def ints(self, column: str) -> np.ndarray:
        return np.array([int(s) for s in self._agents[column]], dtype=np.int64)

    def all_empty(self, column: str) -> bool:
        return all(s == "" for s in self._agents[column])

    @property
    def target(self) -> Optional[dict[str, list[str]]]:
        return self._target

    @property
    def estimate(self) -> Optional[dict[str, list[str]]]:
        return self._estimate

    def last_time_rows(self) -> np.ndarray:
        """Indices (into the agent rows) of the last recorded time."""
        t = self.text("t")
        last = t[-1]
        return np.array([i for i, s in enumerate(t) if s == last])


class Cli:
    """The real `vigil` command line, with its answers cached per session."""

    def __init__(self, binary: Path, scratch: Path):
        self.binary = binary
        self.scratch = scratch
        self._runs: dict[tuple, tuple[dict, Trajectory, Path]] = {}
        self._json: dict[tuple, Any] = {}
        self._counter = 0

    def call(self, *args: str, ok=(0,)) -> subprocess.CompletedProcess:
        p = subprocess.run(
            [str(self.binary), *args], capture_output=True, text=True, cwd=REPO
        )
        assert p.returncode in ok, (
            f"vigil {' '.join(args)} exited {p.returncode}: {p.stderr}"
        )
        return p

    def json(self, *args: str, ok=(0,)) -> Any:
        key = (args, ok)
        if key not in self._json:
            self._json[key] = json.loads(self.call(*args, ok=ok).stdout)
        return self._json[key]

    def run(
        self,
        world: str,
        plant: str = "physics",
        seed: Optional[int] = None,
        duration: Optional[float] = None,
    ) -> tuple[dict, Trajectory, Path]:
        """`vigil run WORLD --out DIR --plant P [--seed] [--duration]`:
        (summary.json, trajectory.csv parsed, DIR). Exit 1 (an `[expect]` not
        met, e.g. in a shortened run) still writes the outputs."""
        key = (world, plant, seed, duration)
        if key not in self._runs:
            self._counter += 1
            out = self.scratch / f"run-{self._counter}"
            args = [world, "--out", str(out), "--plant", plant, "--quiet"]
            if seed is not None:
                args += ["--seed", str(seed)]
            if duration is not None:
                args += ["--duration", repr(float(duration))]
            self.call("run", *args, ok=(0, 1))
            summary = json.loads((out / "summary.json").read_text())
            self._runs[key] = (summary, Trajectory(out / "trajectory.csv"), out)
        return self._runs[key]

    def run_json(
        self,
        world: str,
        plant: str = "physics",
        seed: Optional[int] = None,
        duration: Optional[float] = None,
    ) -> dict:
        """`vigil run WORLD --json`: the summary printed on stdout."""
        args = ["run", world, "--json", "--plant", plant]
        if seed is not None:
            args += ["--seed", str(seed)]
        if duration is not None:
            args += ["--duration", repr(float(duration))]
        return self.json(*args, ok=(0, 1))

    def check_error(self, path: str) -> dict[str, Any]:
        """`vigil check FILE`'s error, parsed: path, line, column, key,
        message (line and column 0 and key "" when absent)."""
        p = self.call("check", path, ok=(2,))
        lines = [
            l
            for l in p.stderr.splitlines()
            if l.startswith("vigil: ") and not l.startswith("vigil: warning")
        ]
        assert lines, f"no error line from vigil check {path}: {p.stderr!r}"
        m = ERROR_LINE.match(lines[-1])
        assert m, f"unparsed error line: {lines[-1]!r}"
        return {
            "path": m["path"],
            "line": int(m["line"] or 0),
            "column": int(m["column"] or 0),
            "key": m["key"] or "",
            "message": m["message"],
        }


def _find_binary() -> Path:
    env = os.environ.get("VIGIL_BIN")
    if env:
        return Path(env)
    binary = REPO / "target" / "release" / "vigil"
    if not binary.exists():
        subprocess.run(["cargo", "build", "--release"], cwd=REPO, check=True)
    return binary


@pytest.fixture(scope="session")
def cli(tmp_path_factory) -> Cli:
    return Cli(_find_binary(), tmp_path_factory.mktemp("cli"))


def assert_trajectory_equal(py: dict, csv_traj: Trajectory, label: str) -> None:
    """run.trajectory against trajectory.csv: every column, exactly."""
    assert py is not None, f"{label}: run.trajectory is None"
    expected_keys = set(FLOAT_COLUMNS) | {"agent", "target", "estimate"}
    header = csv_traj.header
    n = csv_traj.rows

    for col in FLOAT_COLUMNS:
        got = np.asarray(py[col])
        want = csv_traj.floats(col)
        assert got.shape == (n,), f"{label}: {col} shape {got.shape}, CSV has {n} rows"
        if not np.array_equal(got, want, equal_nan=True):
            bad = np.flatnonzero(~((got == want) | (np.isnan(got) & np.isnan(want))))
            i = bad[0]
            pytest.fail(
                f"{label}: column {col!r} differs from trajectory.csv in "
                f"{bad.size} of {n} rows; first at row {i}: "
                f"package {got[i]!r} != CSV {csv_traj.text(col)[i]!r}"
            )

    assert np.array_equal(np.asarray(py["agent"]), csv_traj.ints("agent")), (
        f"{label}: column 'agent' differs from trajectory.csv"
    )

    # sees_target: absent without a target and sensor (the CSV column is empty)
    if csv_traj.all_empty("sees_target"):
        assert "sees_target" not in py, (
            f"{label}: sees_target present although trajectory.csv's column is empty"
        )
    else:
        expected_keys.add("sees_target")
        text = csv_traj.text("sees_target")
        assert set(text) <= {"0", "1"}, f"{label}: CSV sees_target {set(text)}"
        want = np.array([s == "1" for s in text])
        assert np.array_equal(np.asarray(py["sees_target"]), want), (
            f"{label}: sees_target differs from trajectory.csv "
            f"({int(np.sum(np.asarray(py['sees_target']) != want))} rows)"
        )

    if "position_sigma" in header:
        # With [tracking]: the agents' cells are empty in the CSV (the
        # estimate's row holds the σ). Present in run.trajectory per the
        # stubs; its values must be what the CSV holds (empty: NaN).
        expected_keys.add("position_sigma")
        assert "position_sigma" in py, f"{label}: position_sigma missing (world has [tracking])"
        got = np.asarray(py["position_sigma"])
        want = csv_traj.floats("position_sigma")
        assert got.shape == (n,)
        assert np.array_equal(got, want, equal_nan=True), (
            f"{label}: agent-row position_sigma differs from trajectory.csv "
            f"(CSV cells empty: {csv_traj.all_empty('position_sigma')}; "
            f"package first values {got[:3]!r})"
        )
    else:
        assert "position_sigma" not in py, f"{label}: position_sigma without [tracking]"

    if "estimate_error" in header:
        # Per-agent estimates: each agent's own estimate's distance from the target.
        expected_keys.add("estimate_error")
        got = np.asarray(py["estimate_error"])
        want = csv_traj.floats("estimate_error")
        assert got.shape == (n,) and np.array_equal(got, want, equal_nan=True), (
            f"{label}: estimate_error differs from trajectory.csv"
        )
    else:
        assert "estimate_error" not in py, f"{label}: estimate_error without per-agent estimates"

    if "filtered" in header:
        expected_keys.add("filtered")
        want = csv_traj.ints("filtered")
        got = np.asarray(py["filtered"])
        assert np.array_equal(got.astype(np.int64), want), (
            f"{label}: filtered differs from trajectory.csv"
        )
    else:
        assert "filtered" not in py, f"{label}: filtered without [safety]"

    assert set(py) == expected_keys, (
        f"{label}: trajectory keys {sorted(py)} != expected {sorted(expected_keys)}"
    )

    for which, rows in (("target", csv_traj.target), ("estimate", csv_traj.estimate)):
        got = py[which]
        if rows is None:
            assert got is None, f"{label}: trajectory[{which!r}] should be None"
            continue
        assert got is not None, f"{label}: trajectory[{which!r}] is None; CSV has its rows"
        cols = list(POINT_COLUMNS) + (["position_sigma"] if which == "estimate" else [])
        for col in cols:
            assert col in got, f"{label}: trajectory[{which!r}] lacks {col!r}"
        # Compare what the package gives (documented keys, plus any extra
        # column the CSV also has, e.g. accel).
        for col in got:
            assert col in rows, f"{label}: trajectory[{which!r}][{col!r}] is no CSV column"
            a = np.asarray(got[col])
            b = np.array([_cell_float(s) for s in rows[col]])
            assert a.shape == b.shape, f"{label}: {which}.{col} shape {a.shape} != {b.shape}"
            if not np.array_equal(a, b, equal_nan=True):
                i = int(np.flatnonzero(~((a == b) | (np.isnan(a) & np.isnan(b))))[0])
                pytest.fail(
                    f"{label}: trajectory[{which!r}][{col!r}] row {i}: "
                    f"package {a[i]!r} != CSV {rows[col][i]!r}"
                )
