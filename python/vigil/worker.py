"""The worker process of a sweep driven by a Python controller:
``python -m vigil.worker STUDY SPEC``.

``SPEC`` is ``module:callable`` (imported; a class is instantiated once)
or ``pickle:PATH``. The worker loads the controller and the study once,
says it is ready, then answers each request line ``{"index": i,
"trajectory": path | null}`` with run i's journal record as one JSON line,
until its input ends (see ``vigil::cli::sweep_workers`` for the pool). It
ignores Ctrl-C (the parent stops it), and what the controller prints goes
to standard error, not into the protocol.
"""

from __future__ import annotations

import hashlib
import importlib
import json
import os
import pickle
import signal
import sys
from typing import Any


def _resolve(module: str, name: str) -> Any:
    obj: Any = importlib.import_module(module)
    for part in name.split("."):
        obj = getattr(obj, part)
    return obj


def load(spec: str) -> Any:
    """The controller ``spec`` names."""
    if spec.startswith("pickle:"):
        with open(spec[len("pickle:") :], "rb") as f:
            return pickle.load(f)
    module, sep, name = spec.partition(":")
    if not sep or not module or not name:
        raise ValueError(f"expected module:callable, got {spec!r}")
    obj = _resolve(module, name)
    if isinstance(obj, type):
        obj = obj()
    if not callable(obj):
        raise TypeError(f"{spec} is a {type(obj).__name__}, not a callable view -> (N, 2)")
    return obj


def spec_for(controller: Any, folder: str) -> tuple[str, str]:
    """What workers load ``controller`` from, and what the journal names it
    by: ``module:callable`` when it is importable by that name, else a
    pickle in ``folder`` named by its fingerprint."""
    if isinstance(controller, str):
        load(controller)  # a bad name is an error now, not in every worker
        return controller, controller
    module, name = getattr(controller, "__module__", None), getattr(controller, "__qualname__", None)
    if module and name and module != "__main__" and "<" not in name:
        try:
            if _resolve(module, name) is controller:
                return f"{module}:{name}", f"{module}:{name}"
        except Exception:  # noqa: BLE001 - not importable by name: try pickling
            pass
    try:
        data = pickle.dumps(controller)
    except Exception as e:  # noqa: BLE001
        raise ValueError(
            "controller: the sweep's worker processes cannot get it: it must be importable "
            "(a module-level callable, or 'module:callable') or picklable, and pickling it failed: "
            f"{type(e).__name__}: {e}"
        ) from e
    path = os.path.join(folder, "controller.pickle")
    with open(path, "wb") as f:
        f.write(data)
    return f"pickle:{path}", "pickle:" + hashlib.sha256(data).hexdigest()[:16]


def main(argv: list[str]) -> int:
    # The sweep's parent owns Ctrl-C: it stops the workers itself.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    # The protocol keeps the real standard output; whatever the controller
    # prints goes to standard error instead of into the protocol.
    protocol = os.fdopen(os.dup(1), "w", buffering=1)
    os.dup2(2, 1)
    sys.stdout = sys.stderr

    def say(message: str) -> None:
        protocol.write(message + "\n")
        protocol.flush()

    if len(argv) != 2:
        say(json.dumps({"error": "usage: python -m vigil.worker STUDY SPEC"}))
        return 2
    study, spec = argv
    try:
        from . import _vigil

        controller = load(spec)
        worker = _vigil.StudyWorker(study)
    except Exception as e:  # noqa: BLE001 - the parent reports it
        say(json.dumps({"error": f"{type(e).__name__}: {e}"}))
        return 2
    say(json.dumps({"ready": True}))
    for line in sys.stdin:
        request = json.loads(line)
        say(worker.run(request["index"], controller, request.get("trajectory")))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
