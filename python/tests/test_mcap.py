"""run.mcap read back with the `mcap` package from PyPI (the reader the
ROS 2 and Foxglove tooling uses): every message decodes, each channel has
its declared schema and encoding, the poses on /tf are trajectory.csv's at
its recorded times to 1e-9 m, and there is one /tf message per recorded
step."""

from __future__ import annotations

import csv
import json
import math
from collections import Counter

import pytest

mcap_reader = pytest.importorskip("mcap.reader", reason="the mcap package is installed by tests/python.sh")

DECLARED = {
    "/tf": "foxglove.FrameTransforms",
    "/scene": "foxglove.SceneUpdate",
    "/metrics": "vigil.Metrics",
    "/events": "foxglove.Log",
}


@pytest.mark.parametrize("world, plant", [("ring-paper-tracked.toml", "physics"), ("courtyard.toml", "kinematic")])
def test_every_message_reads_back_and_the_poses_are_the_trajectory(cli, tmp_path, world, plant):
    from conftest import world_path

    out = tmp_path / "out"
    cli.call("run", world_path(world), "--plant", plant, "--duration", "40", "--out", str(out), "--mcap", "--quiet", ok=(0, 1))
    rows = {}
    with open(out / "trajectory.csv", newline="") as f:
        for r in csv.DictReader(f):
            if r["agent"] == "estimate":
                continue
            frame = "target" if r["agent"] == "target" else f"agent_{r['agent']}"
            rows[(round(float(r["t"]) * 1e9), frame)] = (float(r["x"]), float(r["y"]), float(r["heading_deg"]))
    times = sorted({t for t, _ in rows})
    counts: Counter = Counter()
    matched = 0
    with open(out / "run.mcap", "rb") as f:
        reader = mcap_reader.make_reader(f)
        summary = reader.get_summary()
        for channel in summary.channels.values():
            schema = summary.schemas[channel.schema_id]
            assert (schema.name, schema.encoding, channel.message_encoding) == (DECLARED[channel.topic], "jsonschema", "json")
            json.loads(schema.data)  # the schema is JSON Schema text
        for schema, channel, message in reader.iter_messages():
            data = json.loads(message.data)
            counts[channel.topic] += 1
            if channel.topic != "/tf":
                continue
            for tf in data["transforms"]:
                key = (message.log_time, tf["child_frame_id"])
                if key not in rows:
                    continue
                x, y, heading = rows[key]
                t = tf["translation"]
                assert abs(t["x"] - x) <= 1e-9 and abs(t["y"] - y) <= 1e-9, (key, t, x, y)
                q = tf["rotation"]
                turned = math.degrees(2 * math.atan2(q["z"], q["w"]))
                assert abs((turned - heading + 180) % 360 - 180) < 1e-6, (key, turned, heading)
                matched += 1
    assert counts["/tf"] == len(times) == counts["/metrics"]
    assert matched == len(rows), f"{matched} of {len(rows)} trajectory rows on /tf"
    assert counts["/scene"] >= 1


def test_a_python_run_writes_the_clis_recording_byte_for_byte(cli, tmp_path):
    import vigil
    from conftest import world_path

    path = world_path("obstacles-safe.toml")
    cli_out = tmp_path / "cli"
    cli.call("run", path, "--duration", "10", "--out", str(cli_out), "--mcap", "--quiet", ok=(0, 1))
    run = vigil.run(vigil.World.load(path), duration=10.0, mcap=True)
    run.write(str(tmp_path / "py"), mcap=True)
    assert (tmp_path / "py" / "run.mcap").read_bytes() == (cli_out / "run.mcap").read_bytes()
    # Without the recording there is none to write.
    bare = vigil.run(vigil.World.load(path), duration=1.0)
    with pytest.raises(vigil.RunError, match="mcap=True"):
        bare.write(str(tmp_path / "bare"), mcap=True)
    bare.write(str(tmp_path / "bare"))
    assert not (tmp_path / "bare" / "run.mcap").exists()


def test_a_controller_study_keeps_one_recording_per_run(tmp_path):
    import textwrap

    import vigil
    from conftest import world_path

    (tmp_path / "gains.py").write_text(
        textwrap.dedent(
            """\
            import numpy as np

            def steer(view):
                ex, ey = view["slot_x"] - view["x"], view["slot_y"] - view["y"]
                turn = np.arctan2(ey + view["slot_vy"], ex + view["slot_vx"]) - view["theta"]
                return np.stack([2.0 * np.arctan2(np.sin(turn), np.cos(turn)), 1.0 - view["v"]], axis=1)
            """
        )
    )
    import sys

    sys.path.insert(0, str(tmp_path))
    try:
        world = vigil.World.load(world_path("hexagon.toml")).with_values({"world.duration": 2.0, "world.settle_time": 1.0})
        (tmp_path / "base.toml").write_text(world.to_toml())
        study = tmp_path / "study.toml"
        study.write_text('base = "base.toml"\nplant = "kinematic"\nseeds = 2\nkeep = "mcap"\n[[axis]]\nkey = "agent.speed_max"\nvalues = [2.0]\n')
        out = tmp_path / "out"
        vigil.sweep(str(study), out=str(out), jobs=2, controller="gains:steer")
        for index in range(2):
            with open(out / "runs" / f"run-{index:06d}.mcap", "rb") as f:
                reader = mcap_reader.make_reader(f)
                counts = Counter(channel.topic for _, channel, _ in reader.iter_messages())
            assert counts["/tf"] > 0 and counts["/tf"] == counts["/metrics"], counts
    finally:
        sys.path.remove(str(tmp_path))
