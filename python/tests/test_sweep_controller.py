"""Studies of a Python controller (issue 27, item 3): ``vigil.sweep(study,
controller=…, jobs=N)`` and ``vigil sweep STUDY --controller
module:callable`` run every point and seed with the controller on worker
processes, with the CLI's journal, resume and files: jobs 1 and 2 give the
same runs.csv, a sweep killed with SIGKILL and resumed gives the
uninterrupted one's, and a controller the workers cannot get is a clear
error before any run."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, os.path.dirname(__file__))
from conftest import _find_binary, world_path  # noqa: E402

import vigil  # noqa: E402

CONTROLLERS = '''
import time
import numpy as np

def proportional(view):
    ex, ey = view["slot_x"] - view["x"], view["slot_y"] - view["y"]
    ax, ay = ex + view["slot_vx"], ey + view["slot_vy"]
    th = view["theta"]
    turn = np.arctan2(ay, ax) - th
    bearing = np.arctan2(np.sin(turn), np.cos(turn))
    speed = np.sqrt(view["slot_vx"] ** 2 + view["slot_vy"] ** 2)
    along = ex * np.cos(th) + ey * np.sin(th)
    return np.stack([2.0 * bearing, 1.5 * (speed + 0.5 * along - view["v"])], axis=1)

def chatty(view):
    print("a controller that prints", view["time"])
    return proportional(view)

def slow(view):
    time.sleep(0.002)
    return proportional(view)

class Gain:
    """A controller object with a reset, picklable."""
    def __init__(self, k=2.0):
        self.k = k
        self.seeds = []
    def reset(self, world, seed):
        self.seeds.append(seed)
    def __call__(self, view):
        out = proportional(view)
        out[:, 0] *= self.k / 2.0
        return out
'''


@pytest.fixture(scope="module")
def setup(tmp_path_factory):
    d = tmp_path_factory.mktemp("sweep-controller")
    (d / "my_controllers.py").write_text(CONTROLLERS)
    sys.path.insert(0, str(d))
    world = vigil.World.load(world_path("hexagon.toml")).with_values(
        {"world.duration": 3.0, "world.settle_time": 1.5}
    )
    (d / "base.toml").write_text(world.to_toml())
    study = d / "study.toml"
    study.write_text(
        textwrap.dedent(
            """\
            base = "base.toml"
            plant = "kinematic"
            seeds = 3

            [[axis]]
            key = "agent.speed_max"
            values = [2.0, 3.0]
            """
        )
    )
    yield d, study
    sys.path.remove(str(d))


def test_jobs_1_and_2_give_the_same_runs_and_the_runs_are_the_controllers(setup, tmp_path):
    d, study = setup
    import my_controllers

    one = vigil.sweep(str(study), out=str(tmp_path / "one"), jobs=1, controller=my_controllers.proportional)
    two = vigil.sweep(str(study), out=str(tmp_path / "two"), jobs=2, controller="my_controllers:proportional")
    a, b = (tmp_path / "one" / "runs.csv").read_bytes(), (tmp_path / "two" / "runs.csv").read_bytes()
    assert a == b
    for name in ["aggregate.csv", "study.json", "plot.svg"]:
        assert (tmp_path / "one" / name).exists()
    status = one["status"] if isinstance(one, dict) else one["status"].to_numpy()
    assert list(status) == ["ok"] * 6
    # Run 4 (point 1: speed_max 3, seed 2 + 1) is vigil.run of that world by the controller.
    world = vigil.World.load(str(d / "base.toml")).with_values({"agent.speed_max": 3.0, "world.seed": 3})
    run = vigil.run(world, "kinematic", controller=my_controllers.proportional, trajectory=False)
    rows = one if isinstance(one, dict) else {k: one[k].to_numpy() for k in one.columns}
    assert rows["converged_at_s"][4] == run.summary["converged_at_s"] or (
        np.isnan(rows["converged_at_s"][4]) and run.summary["converged_at_s"] is None
    )
    assert rows["distance_error_rms"][4] == run.summary["distance_error_rms"]
    named = json.loads((tmp_path / "two" / "study.json").read_text())["study"]["controller"]
    assert named == "my_controllers:proportional"
    law = vigil.sweep(str(study), out=str(tmp_path / "law"), jobs=2)
    assert json.loads((tmp_path / "law" / "study.json").read_text())["study"]["controller"] == "law"
    lrows = law if isinstance(law, dict) else {k: law[k].to_numpy() for k in law.columns}
    assert not np.array_equal(lrows["distance_error_rms"], rows["distance_error_rms"])


def test_a_controller_that_prints_does_not_break_the_workers(setup, tmp_path):
    _, study = setup
    quiet = vigil.sweep(str(study), out=str(tmp_path / "quiet"), jobs=2, controller="my_controllers:proportional")
    loud = vigil.sweep(str(study), out=str(tmp_path / "loud"), jobs=2, controller="my_controllers:chatty")
    status = loud["status"] if isinstance(loud, dict) else loud["status"].to_numpy()
    assert list(status) == ["ok"] * 6
    assert (tmp_path / "quiet" / "runs.csv").read_bytes() == (tmp_path / "loud" / "runs.csv").read_bytes()
    del quiet


def test_a_controller_object_is_pickled_and_reset_per_run(setup, tmp_path):
    _, study = setup
    import my_controllers

    runs = vigil.sweep(str(study), out=str(tmp_path / "obj"), jobs=2, controller=my_controllers.Gain(3.0))
    status = runs["status"] if isinstance(runs, dict) else runs["status"].to_numpy()
    assert list(status) == ["ok"] * 6
    journal = (tmp_path / "obj" / "journal.jsonl").read_text().splitlines()
    assert json.loads(journal[0])["controller"].startswith("pickle:")


def test_a_controller_the_workers_cannot_get_is_a_clear_error(setup, tmp_path):
    _, study = setup
    with pytest.raises(ValueError, match="importable.*picklable"):
        vigil.sweep(str(study), out=str(tmp_path / "x"), controller=lambda view: np.zeros((6, 2)))
    with pytest.raises(Exception, match="no_such_module"):
        vigil.sweep(str(study), out=str(tmp_path / "y"), controller="no_such_module:f")


def test_a_killed_sweep_resumed_gives_the_uninterrupted_runs(setup, tmp_path):
    d, study = setup
    whole = tmp_path / "whole"
    vigil.sweep(str(study), out=str(whole), jobs=2, controller="my_controllers:slow")
    out = tmp_path / "killed"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(d)] + sys.path)}
    code = f"import vigil; vigil.sweep({str(study)!r}, out={str(out)!r}, jobs=2, controller='my_controllers:slow')"
    p = subprocess.Popen([sys.executable, "-c", code], env=env, start_new_session=True)
    journal = out / "journal.jsonl"
    deadline = time.time() + 60
    while time.time() < deadline:
        if journal.exists() and len(journal.read_text().splitlines()) >= 3:
            break
        time.sleep(0.01)
    os.killpg(p.pid, signal.SIGKILL)
    p.wait()
    done = len(journal.read_text().splitlines()) - 1
    assert 2 <= done < 6, f"{done} runs done when killed"
    assert not (out / "runs.csv").exists()
    with pytest.raises(Exception, match="resume"):
        vigil.sweep(str(study), out=str(out), jobs=2, controller="my_controllers:slow")
    with pytest.raises(Exception, match="controller"):
        vigil.sweep(str(study), out=str(out), jobs=2, controller="my_controllers:proportional", resume=True)
    vigil.sweep(str(study), out=str(out), jobs=1, controller="my_controllers:slow", resume=True)
    assert (out / "runs.csv").read_bytes() == (whole / "runs.csv").read_bytes()


def test_the_cli_runs_a_controller_study(setup, tmp_path):
    d, study = setup
    python_side = tmp_path / "py"
    vigil.sweep(str(study), out=str(python_side), jobs=2, controller="my_controllers:proportional")
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(d)] + sys.path)}
    cli = tmp_path / "cli"
    args = [str(_find_binary()), "sweep", str(study), "--out", str(cli), "--jobs", "2", "--quiet"]
    args += ["--controller", "my_controllers:proportional", "--python", sys.executable]
    subprocess.run(args, env=env, check=True)
    assert (cli / "runs.csv").read_bytes() == (python_side / "runs.csv").read_bytes()
    bad = subprocess.run(args[:-4] + ["--controller", "my_controllers:nothing", "--python", sys.executable],
                         env=env, capture_output=True, text=True)
    assert bad.returncode == 2
    assert "nothing" in bad.stderr
