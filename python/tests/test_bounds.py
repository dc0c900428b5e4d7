"""The command line's input bounds, in Python (issue 26, item 3).

`World.from_toml` and `World.load` refuse more than a world file's 16 MiB
before any large allocation; `from_dict` and `with_values` refuse values
bigger or deeper than a world file may hold, with `WorldError`; errors
that `with_values` causes are located at the override.
"""

from __future__ import annotations

import os
import resource
import sys

import pytest

sys.path.insert(0, os.path.dirname(__file__))
from conftest import world_path  # noqa: E402

import vigil  # noqa: E402

LIMIT = 16 * 1024 * 1024


def _peak_mb() -> float:
    # Linux reports ru_maxrss in kB.
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def _base_text() -> str:
    with open(world_path("hexagon.toml")) as f:
        return f.read()


def test_from_toml_refuses_a_36_mib_string_at_once():
    text = _base_text() + "# " + "x" * (36 * 1024 * 1024) + "\n"
    before = _peak_mb()
    with pytest.raises(vigil.WorldError) as e:
        vigil.World.from_toml(text)
    grown = _peak_mb() - before
    print(f"36 MiB of TOML refused: peak resident memory +{grown:.1f} MB: {e.value}")
    assert "limited to 16777216 bytes" in str(e.value)
    # The string itself is 36 MB; the refusal must not copy or parse it
    # (it used to peak at 1.4 GB).
    assert grown < 20, f"refusing it grew the peak by {grown:.0f} MB"
    # Multi-byte characters are counted as the bytes they are.
    wide = _base_text() + "# " + "é" * (9 * 1024 * 1024) + "\n"
    with pytest.raises(vigil.WorldError, match="limited to 16777216 bytes"):
        vigil.World.from_toml(wide)


def test_load_refuses_a_file_over_the_limit(tmp_path):
    path = tmp_path / "big.toml"
    path.write_text(_base_text() + "# " + "x" * (LIMIT + 10) + "\n")
    with pytest.raises(vigil.WorldError, match="larger than 16777216 bytes"):
        vigil.World.load(str(path))


def test_from_dict_refuses_too_much_or_too_deep():
    w = vigil.World.load(world_path("hexagon.toml"))
    base = {"world": {"dt": 0.01, "duration": 1.0}}
    # 3 million list items: refused from the list's length, before they are read.
    big = dict(base, formation={"notes": [0] * 3_000_000})
    before = _peak_mb()
    with pytest.raises(vigil.WorldError) as e:
        vigil.World.from_dict(big)
    assert "limit for world files" in str(e.value) and e.value.key == "formation.notes"
    assert _peak_mb() - before < 20
    # A long string, a deep nest.
    with pytest.raises(vigil.WorldError, match="limit for world files"):
        vigil.World.from_dict(dict(base, world={"name": "n" * (LIMIT + 1)}))
    deep: dict = {}
    here = deep
    for _ in range(40):
        here["a"] = {}
        here = here["a"]
    with pytest.raises(vigil.WorldError, match="nests deeper than 32 levels"):
        vigil.World.from_dict({"world": deep})
    # with_values has the same bounds.
    with pytest.raises(vigil.WorldError, match="limit for world files"):
        w.with_values({"world.name": "n" * (LIMIT + 1)})
    with pytest.raises(vigil.WorldError, match="nests deeper"):
        w.with_values({"world.extra": deep})


def test_with_values_errors_are_located_at_the_override():
    w = vigil.World.load(world_path("hexagon.toml"))
    with pytest.raises(vigil.WorldError) as e:
        w.with_values({"world.dt": float("nan")})
    message = str(e.value)
    assert message.startswith("with_values: `world.dt`: expected a finite number"), message
    assert e.value.path == "with_values" and e.value.key == "world.dt"
    assert "hexagon.toml" not in message
    # An error between keys names the overrides and the world they were set on.
    with pytest.raises(vigil.WorldError) as e:
        w.with_values({"agent.speed_min": 3.0})
    assert "with_values" in str(e.value), str(e.value)
