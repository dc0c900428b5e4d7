"""Runs release the GIL (two threads, two runs: about the time of one),
report progress, stop on request (RunError) and on Ctrl-C
(KeyboardInterrupt)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time

import pytest

sys.path.insert(0, os.path.dirname(__file__))
from conftest import world_path  # noqa: E402

import vigil  # noqa: E402

# swarm-1000.toml for 40 s (2,000 steps of 1,000 agents): about 1 s here.
CONCURRENT_DURATION = 40.0


def _swarm():
    return vigil.World.load(world_path("swarm-1000.toml"))


def _process_ratio(cli):
    """Wall time of two `vigil run` processes side by side over one alone, best of 2."""
    args = [str(cli.binary), "run", world_path("swarm-1000.toml"), "--duration", str(CONCURRENT_DURATION),
            "--seed", "1001", "--quiet"]
    singles, pairs = [], []
    for _ in range(2):
        t0 = time.perf_counter()
        subprocess.run(args, check=True, capture_output=True)
        singles.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        procs = [subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL) for _ in range(2)]
        for p in procs:
            p.wait()
        pairs.append(time.perf_counter() - t0)
    return min(pairs) / min(singles)


def test_two_threads_take_about_the_time_of_one(cli):
    cpus = os.cpu_count() or 1
    if cpus < 2:
        print(f"skipped: os.cpu_count() = {cpus}; two runs cannot overlap on one core")
        pytest.skip(f"os.cpu_count() = {cpus} < 2")
    cpus = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else cpus
    if cpus < 2:
        print(f"skipped: {cpus} usable CPU(s); two runs cannot overlap")
        pytest.skip(f"{cpus} usable CPU < 2")
    # Calibrate: can this machine run two such runs side by side at all?
    # (Another job on a core makes any two runs take twice one, GIL or not.)
    process_ratio = _process_ratio(cli)
    if process_ratio >= 1.3:
        print(f"skipped: two `vigil run` processes take {process_ratio:.2f}× one: no free second core now")
        pytest.skip(f"machine busy: two CLI processes take {process_ratio:.2f}× one")
    w1 = _swarm()
    w2 = _swarm().with_values({"world.seed": 1001})

    def one(w):
        vigil.run(w, duration=CONCURRENT_DURATION, trajectory=False)

    one(w1)  # warm-up
    singles, pairs = [], []
    for _ in range(3):
        t0 = time.perf_counter()
        one(w1)
        singles.append(time.perf_counter() - t0)

        errors = []

        def target(w):
            try:
                one(w)
            except BaseException as e:  # noqa: BLE001
                errors.append(e)

        threads = [threading.Thread(target=target, args=(w,)) for w in (w1, w2)]
        t0 = time.perf_counter()
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        pairs.append(time.perf_counter() - t0)
        assert not errors, errors
        if min(pairs) < 1.4 * min(singles) * 0.9:
            break  # clearly within the bound
    single, pair = min(singles), min(pairs)
    print(
        f"one run {single:.3f} s, two in two threads {pair:.3f} s: {pair / single:.2f}× "
        f"(two CLI processes: {process_ratio:.2f}×)"
    )
    assert single > 0.2, f"the run is too short ({single:.3f} s) to measure"
    assert pair < 1.4 * single, (
        f"two threads took {pair:.3f} s, {pair / single:.2f}× one run ({single:.3f} s): "
        "is the GIL released during vigil.run?"
    )


def test_other_python_threads_run_during_a_run():
    # while a run holds no GIL, a Python thread keeps counting
    w = _swarm()
    count = 0
    stop = threading.Event()

    def counter():
        nonlocal count
        while not stop.is_set():
            count += 1
            time.sleep(0.001)

    t = threading.Thread(target=counter)
    t.start()
    try:
        t0 = time.perf_counter()
        vigil.run(w, duration=20.0, trajectory=False)
        elapsed = time.perf_counter() - t0
    finally:
        stop.set()
        t.join()
    # a thread starved of the GIL would count a handful (switch interval 5 ms)
    assert count > 0.2 * elapsed / 0.0011, (count, elapsed)


def test_progress_reports_fractions_every_64_steps():
    w = vigil.World.load(world_path("hexagon.toml"))  # 4,000 steps
    seen = []
    run = vigil.run(w, progress=lambda f: seen.append(f), trajectory=False)
    steps = run.summary["steps"]
    assert steps == 4000
    want = [k / steps for k in range(1, steps + 1) if k % 64 == 0 or k == steps]
    assert seen == want, (seen[:3], seen[-2:], len(seen), len(want))
    assert all(isinstance(f, float) for f in seen)


def test_progress_returning_true_or_none_continues():
    w = vigil.World.load(world_path("hexagon.toml"))
    a = vigil.run(w, progress=lambda f: True, trajectory=False)
    b = vigil.run(w, progress=lambda f: None, trajectory=False)
    assert a.summary["steps"] == b.summary["steps"] == 4000


def test_progress_returning_false_raises_run_error():
    w = vigil.World.load(world_path("hexagon.toml"))
    calls = []

    def progress(f):
        calls.append(f)
        return len(calls) < 3

    with pytest.raises(vigil.RunError) as e:
        vigil.run(w, progress=progress)
    assert isinstance(e.value, RuntimeError)
    assert len(calls) == 3, calls
    assert "stopped" in str(e.value), str(e.value)


def test_progress_false_at_the_end_still_raises():
    w = vigil.World.load(world_path("hexagon.toml"))
    with pytest.raises(vigil.RunError):
        vigil.run(w, progress=lambda f: f < 1.0, trajectory=False)


def test_progress_exception_propagates_not_a_panic():
    w = vigil.World.load(world_path("hexagon.toml"))

    class Boom(Exception):
        pass

    def progress(f):
        raise Boom("from the callback")

    with pytest.raises(Exception) as e:
        vigil.run(w, progress=progress)
    assert isinstance(e.value, (Boom, vigil.RunError)), type(e.value)
    assert "Panic" not in type(e.value).__name__


# Ctrl-C is tested in a child interpreter: a signal that went wrong there
# cannot take this test session with it.
CTRL_C_SCRIPT = r"""
import os, signal, sys, threading, time
# A child of a non-interactive shell may inherit SIGINT ignored: Ctrl-C
# must reach Python's handler for the test to mean anything.
signal.signal(signal.SIGINT, signal.default_int_handler)
import vigil

swarm = vigil.World.load(sys.argv[1])
study = sys.argv[2] if len(sys.argv) > 2 else None
if study:
    vigil.sweep(study, jobs=1)

def once(kind):
    timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
    t0 = time.perf_counter()
    timer.start()
    try:
        if kind == "run":
            vigil.run(swarm, duration=600.0, trajectory=False)  # ~15 s uninterrupted
        else:
            vigil.Simulation(swarm).run(30000)  # ~15 s uninterrupted
    except KeyboardInterrupt:
        print(kind, "interrupted", round(time.perf_counter() - t0, 3), flush=True)
    else:
        print(kind, "not-interrupted", round(time.perf_counter() - t0, 3), flush=True)
    finally:
        timer.cancel()

once("run")
once("simulation")
once("run")
print("alive", flush=True)
"""


def _ctrl_c_child(tmp_path, study=None):
    args = [sys.executable, "-c", CTRL_C_SCRIPT, world_path("swarm-1000.toml")]
    if study:
        args.append(study)
    p = subprocess.run(args, capture_output=True, text=True, cwd=tmp_path, timeout=180)
    return p, p.stdout.splitlines()


def _assert_interrupted(p, lines, what):
    assert p.returncode == 0, (
        f"{what}: the interpreter died (exit {p.returncode}) after {lines}; stderr: {p.stderr[-500:]}"
    )
    assert lines[-1] == "alive", lines
    for line in lines[:-1]:
        kind, verdict, seconds = line.split()
        assert verdict == "interrupted", f"{what}: {kind}: {line}"
        assert float(seconds) < 3.0, f"{what}: {kind} ended {seconds} s after its start; Ctrl-C came at 0.3 s"


@pytest.mark.skipif(not hasattr(signal, "SIGINT"), reason="no SIGINT")
def test_ctrl_c_interrupts_runs(tmp_path):
    """vigil.run and Simulation.run raise KeyboardInterrupt soon after
    Ctrl-C, each time (three Ctrl-Cs in one interpreter)."""
    p, lines = _ctrl_c_child(tmp_path)
    _assert_interrupted(p, lines, "Ctrl-C")


@pytest.mark.skipif(not hasattr(signal, "SIGINT"), reason="no SIGINT")
def test_ctrl_c_still_raises_after_a_sweep(tmp_path):
    """After vigil.sweep, Ctrl-C must still be Python's KeyboardInterrupt:
    the sweep must not leave the CLI's signal watch (a second signal ends
    the process) installed in the interpreter."""
    study = tmp_path / "tiny.toml"
    study.write_text(
        f'base = "{world_path("hexagon.toml")}"\nseeds = 1\n'
        '[[axis]]\nkey = "formation.b1"\nvalues = [2.0]\n'
    )
    p, lines = _ctrl_c_child(tmp_path, str(study))
    _assert_interrupted(p, lines, "Ctrl-C after vigil.sweep")


@pytest.mark.skipif(not hasattr(signal, "SIGTERM"), reason="no SIGTERM")
def test_sigterm_still_ends_the_interpreter_after_a_sweep(tmp_path):
    """SIGTERM ends a Python process (its default action); after vigil.sweep
    it must still do so the first time."""
    study = tmp_path / "tiny.toml"
    study.write_text(
        f'base = "{world_path("hexagon.toml")}"\nseeds = 1\n'
        '[[axis]]\nkey = "formation.b1"\nvalues = [2.0]\n'
    )
    script = (
        "import sys, time, vigil\n"
        "vigil.sweep(sys.argv[1], jobs=1)\n"
        "print('ready', flush=True)\n"
        "time.sleep(20)\n"
        "print('still-alive', flush=True)\n"
    )
    child = subprocess.Popen(
        [sys.executable, "-c", script, str(study)], stdout=subprocess.PIPE, text=True, cwd=tmp_path
    )
    try:
        assert child.stdout.readline().strip() == "ready"
        child.send_signal(signal.SIGTERM)
        try:
            rc = child.wait(timeout=5)
        except subprocess.TimeoutExpired:
            rc = None
        assert rc == -signal.SIGTERM, (
            f"after vigil.sweep, SIGTERM did not end the interpreter (exit {rc}; "
            "the sweep left the CLI's signal watch installed)"
        )
    finally:
        if child.poll() is None:
            child.kill()
            child.wait()


SWEEP_CTRL_C_SCRIPT = r"""
import os, signal, sys, threading, time
signal.signal(signal.SIGINT, signal.default_int_handler)
import vigil

timer = threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT))
t0 = time.perf_counter()
timer.start()
try:
    vigil.sweep(sys.argv[1], out=sys.argv[2], jobs=1)  # minutes uninterrupted
except KeyboardInterrupt:
    print("sweep interrupted", round(time.perf_counter() - t0, 3), flush=True)
else:
    print("sweep not-interrupted", round(time.perf_counter() - t0, 3), flush=True)
# Ctrl-C is still Python's afterwards.
try:
    threading.Timer(0.2, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
    time.sleep(5)
    print("sleep not-interrupted 5", flush=True)
except KeyboardInterrupt:
    print("sleep interrupted 0.2", flush=True)
print("alive", flush=True)
"""


@pytest.mark.skipif(not hasattr(signal, "SIGINT"), reason="no SIGINT")
def test_ctrl_c_interrupts_a_sweep(tmp_path):
    """vigil.sweep raises KeyboardInterrupt soon after Ctrl-C (the runs in
    flight stop at their next check), and leaves Ctrl-C working."""
    study = tmp_path / "long.toml"
    study.write_text(
        f'base = "{world_path("swarm-1000.toml")}"\nseeds = 4\n'
        '[[axis]]\nkey = "world.duration"\nvalues = [600.0]\n'
    )
    p = subprocess.run(
        [sys.executable, "-c", SWEEP_CTRL_C_SCRIPT, str(study), str(tmp_path / "out")],
        capture_output=True, text=True, cwd=tmp_path, timeout=180,
    )
    lines = p.stdout.splitlines()
    _assert_interrupted(p, lines, "Ctrl-C during vigil.sweep")
