"""vigil.World: load / from_toml / from_dict / with_values / to_toml /
check / warnings against `vigil check`, and WorldError against the CLI's
located errors for the bad-world corpus under tests/bad-worlds/."""

from __future__ import annotations

import os
import re
import shutil
from pathlib import Path
import sys

try:
    import tomllib
except ModuleNotFoundError:  # Python < 3.11: the same parser, from PyPI
    import tomli as tomllib

import pytest

sys.path.insert(0, os.path.dirname(__file__))
from conftest import BAD_WORLDS, LARGE_WORLDS, shipped_worlds, world_path  # noqa: E402

import vigil  # noqa: E402

WORLDS = shipped_worlds()
BAD = sorted(p.name for p in BAD_WORLDS.glob("*.toml"))

# Files whose bytes are not UTF-8: only World.load can be given them.
NOT_TEXT = {"binary-junk.toml", "invalid-utf8.toml"}


def test_exception_classes():
    assert issubclass(vigil.WorldError, ValueError)
    assert issubclass(vigil.RunError, RuntimeError)
    assert isinstance(vigil.__version__, str) and vigil.__version__


def test_bad_world_corpus_is_large_enough(cli):
    located = [n for n in BAD if cli.check_error(str(BAD_WORLDS / n))["key"]]
    assert len(BAD) >= 10 and len(located) >= 10, (len(BAD), len(located))


def _cli_error(cli, name):
    return cli.check_error(str(BAD_WORLDS / name))


def _assert_error_matches(err, want, path, label):
    assert isinstance(err, vigil.WorldError), type(err)
    assert isinstance(err, ValueError)
    got = {"path": err.path, "line": err.line, "column": err.column, "key": err.key}
    exp = {"path": path, "line": want["line"], "column": want["column"], "key": want["key"]}
    assert got == exp, f"{label}: WorldError fields {got} != CLI {exp} ({want['message']!r})"
    assert want["message"] in str(err), (
        f"{label}: str(WorldError) {str(err)!r} lacks the CLI's message {want['message']!r}"
    )


@pytest.mark.parametrize("name", BAD)
def test_load_bad_world_raises_located_world_error(cli, name):
    want = _cli_error(cli, name)
    path = str(BAD_WORLDS / name)
    assert want["path"] == path
    with pytest.raises(vigil.WorldError) as e:
        vigil.World.load(path)
    _assert_error_matches(e.value, want, path, f"World.load({name})")


@pytest.mark.parametrize("name", [n for n in BAD if n not in NOT_TEXT])
def test_from_toml_bad_world_raises_located_world_error(cli, name):
    want = _cli_error(cli, name)
    text = (BAD_WORLDS / name).read_text(encoding="utf-8")
    with pytest.raises(vigil.WorldError) as e:
        vigil.World.from_toml(text)
    _assert_error_matches(e.value, want, "<string>", f"World.from_toml({name})")
    with pytest.raises(vigil.WorldError) as e:
        vigil.World.from_toml(text, name="my-world.toml")
    _assert_error_matches(e.value, want, "my-world.toml", f"World.from_toml({name}, name=)")


def test_load_missing_file_raises():
    with pytest.raises((vigil.WorldError, OSError)):
        vigil.World.load(str(BAD_WORLDS / "no-such-world.toml"))


def test_world_error_example_from_readme():
    path = str(BAD_WORLDS / "fov-400.toml")
    with pytest.raises(ValueError) as e:  # catchable as a ValueError
        vigil.World.load(path)
    err = e.value
    assert (err.line, err.column, err.key) == (7, 22, "agent.sensor.fov_deg")
    assert "expected 0.01 ≤ fov_deg ≤ 360, got 400" in str(err)


# --- check, properties, to_toml, from_dict -----------------------------------------


@pytest.mark.parametrize("name", WORLDS)
def test_check_is_the_cli_scenario(cli, name):
    path = world_path(name)
    w = vigil.World.load(path)
    want = cli.json("check", path, "--json")
    assert w.check() == want
    # and summary.json's `scenario` entry (a large world's run is another test's)
    if name not in LARGE_WORLDS:
        assert w.check() == cli.run_json(path)["scenario"]


@pytest.mark.parametrize("name", WORLDS)
def test_properties(name):
    w = vigil.World.load(world_path(name))
    s = w.check()
    assert w.name == s["name"]
    assert w.duration == s["duration"]
    assert w.dt == s["dt"]
    assert w.agents == len(s["formation"]["slots"])
    assert w.agents == len(s["initial"])


@pytest.mark.parametrize("name", WORLDS)
def test_to_toml_round_trips(cli, tmp_path, name):
    w = vigil.World.load(world_path(name))
    text = w.to_toml()
    assert isinstance(text, str)
    tomllib.loads(text)  # valid TOML
    # Named as the file, its relative paths (a recorded track) resolve beside it.
    named = str(world_path(name))
    again = vigil.World.from_toml(text, named)
    assert again.check() == w.check()
    assert again.to_toml() == text or vigil.World.from_toml(again.to_toml(), named).check() == w.check()
    # the CLI reads the text as the same world (its logs copied beside it)
    tracks = Path(world_path(name)).parent / "tracks"
    if tracks.is_dir():
        shutil.copytree(tracks, tmp_path / "tracks")
    f = tmp_path / "w.toml"
    f.write_text(text)
    assert cli.json("check", str(f), "--json") == w.check()


@pytest.mark.parametrize("name", WORLDS)
def test_from_dict_equals_file(name):
    with open(world_path(name), "rb") as f:
        d = tomllib.load(f)
    # A dict has no file: its relative paths resolve in the working
    # directory, so a recorded track is named from the world file's.
    if "track" in d.get("target", {}):
        d["target"]["track"] = str(Path(world_path(name)).parent / d["target"]["track"])
    w = vigil.World.from_dict(d)
    assert w.check() == vigil.World.load(world_path(name)).check()


def test_default_name_is_the_file_name(cli, tmp_path):
    text = "\n".join(l for l in open(world_path("hexagon.toml")).read().splitlines() if not l.startswith("name"))
    f = tmp_path / "nameless.toml"
    f.write_text(text)
    want = cli.json("check", str(f), "--json")["name"]
    assert want == "nameless"
    assert vigil.World.load(str(f)).name == want
    assert vigil.World.load(str(f)).check() == cli.json("check", str(f), "--json")
    assert vigil.World.from_toml(text, name="nameless.toml").name == want


def test_from_dict_error_has_key_and_no_position():
    with open(world_path("hexagon.toml"), "rb") as f:
        d = tomllib.load(f)
    d["agent"]["mass"] = -1.0
    with pytest.raises(vigil.WorldError) as e:
        vigil.World.from_dict(d)
    err = e.value
    assert err.key == "agent.mass"
    assert (err.line, err.column) == (0, 0)
    assert err.path == "<dict>"
    assert "expected a number > 0" in str(err)
    # The message cites no line of the TOML the package generated.
    assert str(err).startswith("<dict>: `agent.mass`: "), str(err)


def test_from_dict_unknown_key():
    with open(world_path("hexagon.toml"), "rb") as f:
        d = tomllib.load(f)
    d["world"]["durration"] = 3.0
    with pytest.raises(vigil.WorldError) as e:
        vigil.World.from_dict(d)
    assert e.value.key == "world.durration"
    assert "unknown key `durration`" in str(e.value)


def test_from_dict_with_nested_arrays_of_tables():
    # [[obstacle]] and [[event]] as lists of dicts
    for name in ("obstacles.toml", "ring-fault-too-many.toml"):
        with open(world_path(name), "rb") as f:
            d = tomllib.load(f)
        w = vigil.World.from_dict(d)
        s = w.check()
        assert len(s["obstacles"]) == len(d.get("obstacle", []))
        assert len(s["events"]) == len(d.get("event", []))


# --- with_values ---------------------------------------------------------------------


def test_with_values_agent_count(cli, tmp_path):
    path = world_path("ring-paper.toml")
    w = vigil.World.load(path)
    assert w.agents == 6
    w4 = w.with_values({"formation.agents": 4})
    assert w4.agents == 4
    assert w.agents == 6, "with_values must return a copy"
    s = w4.check()
    assert s["formation"]["ring"]["agents"] == 4
    assert len(s["formation"]["slots"]) == 4
    assert len(s["initial"]) == 4
    # the same as the CLI on the file edited by hand
    text = open(path).read()
    edited, n = re.subn(r'(?m)^agents = "paper"', "agents = 4", text)
    assert n == 1
    f = tmp_path / "ring-4.toml"
    f.write_text(edited)
    assert s == cli.json("check", str(f), "--json")
    # and it round-trips through TOML
    assert vigil.World.from_toml(w4.to_toml()).check() == s


def test_with_values_several_keys_and_array_index(cli, tmp_path):
    path = world_path("ring-fault-hold.toml")
    w = vigil.World.load(path)
    w2 = w.with_values({"event.0.at": 30.0, "world.seed": 9, "agent.speed_max": 2.5})
    s = w2.check()
    assert s["events"][0]["at"] == 30.0
    assert s["seed"] == 9
    assert s["agent"]["speed_max"] == 2.5
    assert w.check()["events"][0]["at"] == 60.0
    f = tmp_path / "w.toml"
    f.write_text(w2.to_toml())
    assert cli.json("check", str(f), "--json") == s


def test_with_values_makes_tables(cli):
    w = vigil.World.load(world_path("hexagon.toml"))
    w2 = w.with_values({"agent.noise.position": 0.02})
    assert w2.check()["agent"]["noise"]["position"] == 0.02


def test_with_values_invalid_raises_world_error():
    w = vigil.World.load(world_path("ring-paper.toml"))
    with pytest.raises(vigil.WorldError) as e:
        w.with_values({"agent.radius": -1.0})
    assert e.value.key == "agent.radius"
    assert not re.search(r":\d+:\d+:", str(e.value)), str(e.value)
    with pytest.raises(vigil.WorldError) as e:
        w.with_values({"world.durration": 3.0})
    assert e.value.key == "world.durration"


def test_with_values_changes_the_run(cli):
    # study-like use: a key set from Python runs like the CLI on that world
    w = vigil.World.load(world_path("ring-naive.toml")).with_values({"formation.agents": 6})
    r = vigil.run(w, trajectory=False)
    assert r.summary["agents"] == 6
    assert r.summary["scenario"] == w.check()


# --- warnings ------------------------------------------------------------------------


def _cli_warnings(cli, path):
    out = cli.call("check", path).stdout
    return [l.strip()[len("warning: "):] for l in out.splitlines() if l.strip().startswith("warning: ")]


@pytest.mark.parametrize("name", ["swarm-1000.toml", "hexagon.toml", "ring-paper.toml", "crossing.toml"])
def test_warnings_are_the_cli_warnings(cli, name):
    path = world_path(name)
    want = _cli_warnings(cli, path)
    got = vigil.World.load(path).warnings()
    assert isinstance(got, list) and all(isinstance(s, str) for s in got)
    assert len(got) == len(want), (got, want)
    for w in want:
        assert any(w in g for g in got), f"CLI warning {w!r} not in {got}"


def test_warning_for_odd_dt():
    w = vigil.World.load(world_path("hexagon.toml")).with_values({"world.dt": 0.2})
    assert any("dt" in s for s in w.warnings()), w.warnings()


def test_numpy_values_are_the_python_values_they_hold():
    np = pytest.importorskip("numpy")
    w = vigil.World.load(world_path("hexagon.toml"))
    arrays = w.with_values({"world.seed": np.int64(9), "formation.b1": np.array(2.5),
                            "formation.path.velocity": np.array([1.0, 0.5])})
    plain = w.with_values({"world.seed": 9, "formation.b1": 2.5, "formation.path.velocity": [1.0, 0.5]})
    assert arrays.to_toml() == plain.to_toml()
    # A NumPy bool is a bool, refused where a number goes (it used to pass as 1.0).
    with pytest.raises(vigil.WorldError, match="boolean"):
        w.with_values({"agent.radius": np.bool_(True)})
