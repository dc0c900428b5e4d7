"""Vigil from Python: worlds, runs, plans and studies, with NumPy arrays and a
step-by-step API for your own controllers. See ``__init__.pyi`` for every
name's signature and documentation."""

from ._vigil import (  # noqa: F401
    RunError,
    Run,
    Simulation,
    World,
    WorldError,
    __version__,
    plan,
    run,
    sweep,
)


def _to_pandas(self):
    """The agents' trajectory rows as a pandas DataFrame (pandas must be installed)."""
    import pandas

    t = self.trajectory
    if t is None:
        raise RunError("to_pandas: this run kept no trajectory (run with trajectory=True)")
    return pandas.DataFrame({k: v for k, v in t.items() if k not in ("target", "estimate")})


Run.to_pandas = _to_pandas

__all__ = ["World", "Run", "Simulation", "WorldError", "RunError", "run", "plan", "sweep", "__version__"]
