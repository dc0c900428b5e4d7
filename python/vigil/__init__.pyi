"""Vigil from Python: formation control and cooperative surveillance of a
moving target by nonholonomic ground robots, simulated on Rapier.

Five lines::

    import vigil
    world = vigil.World.load("worlds/ring-paper.toml")
    run = vigil.run(world)
    print(run.summary["coverage_settled"])
    x = run.trajectory["x"]          # NumPy float64, one entry per agent row
"""

from typing import Any, Callable, Mapping, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

__version__: str

class WorldError(ValueError):
    """A world (or study) that cannot be read: the CLI's message, located.

    ``path`` is the file (or ``"<string>"``, ``"<dict>"``), ``line`` and
    ``column`` count from 1 (0 when the error has no position, e.g. for a
    dict), ``key`` is the dotted key (``"agent.radius"``; may be empty)."""

    path: str
    line: int
    column: int
    key: str

class RunError(RuntimeError):
    """A run that failed: the plant could not be built, the state diverged,
    or it was interrupted (``KeyboardInterrupt`` is raised for Ctrl-C)."""

class World:
    """A resolved world file (immutable)."""

    @staticmethod
    def load(path: str) -> "World":
        """Reads and validates a world file (as ``vigil check``)."""
    @staticmethod
    def from_toml(text: str, name: str = "<string>") -> "World":
        """A world from TOML text; ``name`` names it in errors."""
    @staticmethod
    def from_dict(d: Mapping[str, Any]) -> "World":
        """A world from a dict shaped like the TOML file (tables as dicts,
        arrays of tables as lists of dicts)."""
    def with_values(self, values: Mapping[str, Any]) -> "World":
        """A copy with values set at dotted keys, as studies set them
        (``{"formation.agents": 4, "event.0.at": 30.0}``)."""
    def check(self) -> dict[str, Any]:
        """The resolved scenario, as summary.json's ``scenario`` entry."""
    def warnings(self) -> list[str]:
        """What ``vigil check`` warns about."""
    def to_toml(self) -> str:
        """The world's TOML text."""
    @property
    def name(self) -> str: ...
    @property
    def agents(self) -> int: ...
    @property
    def duration(self) -> float: ...
    @property
    def dt(self) -> float: ...

class Run:
    """The result of :func:`run`."""

    @property
    def summary(self) -> dict[str, Any]:
        """summary.json's keys and values exactly."""
    @property
    def trajectory(self) -> Optional[dict[str, Any]]:
        """trajectory.csv's columns as NumPy arrays (one entry per agent row):
        ``t``, ``x``, ``y``, ``heading_deg``, ``speed``, ``turn_rate_deg_s``,
        ``accel``, ``e_dist``, ``e_angle_deg`` (float64), ``agent`` (int64),
        ``sees_target`` (bool; absent without a target and sensor),
        ``position_sigma`` (float64, with ``[tracking]``), ``estimate_error``
        (float64, with per-agent estimates: ``fusion`` "local" or "ci"),
        ``filtered`` (uint8, with ``[safety]``); ``target`` and ``estimate``: dicts of the
        target's and the estimate's rows (``t``, ``x``, ``y``,
        ``heading_deg``, ``speed``, ``turn_rate_deg_s``, and for the estimate
        ``position_sigma``), or None. None when run with ``trajectory=False``."""
    def to_pandas(self) -> Any:
        """The agents' rows as a pandas DataFrame (pandas is not a dependency)."""
    def figure_svg(self) -> str:
        """plot.svg's text."""
    def replay_html(self) -> str:
        """replay.html's text: one self-contained page (no network) that
        plays the run back in a browser."""
    def write(self, dir: str, mcap: bool = False) -> None:
        """Writes the CLI's files (trajectory.csv, plot.svg, replay.html,
        summary.json; with ``mcap``, run.mcap too, as ``vigil run --mcap``:
        the run must have been made with ``mcap=True``) into ``dir`` as
        ``vigil run --out`` does: the folder locked while writing, every
        file checked replaceable first, each sealed before any is renamed
        into place. Raises RunError when another run holds the folder or
        something stands in a file's way."""

#: What a controller is given at each of its ticks (``[controller]
#: period``): a dict of what the team may know. Per agent, float64 arrays of
#: shape (N,): ``x``, ``y`` (m), ``theta`` (rad), ``v`` (m/s) as each agent
#: reads itself (truth plus ``[agent] noise``), ``omega`` (rad/s, its gyro),
#: ``alive`` (bool; a failed agent's command is ignored), ``slot_x``,
#: ``slot_y``, ``slot_vx``, ``slot_vy``: its slot point and the point's
#: velocity (a navigation task's goal). Team-wide: ``time`` and ``hold``
#: (s: how long the commands are held), ``target`` (a dict ``x``, ``y``,
#: ``vx``, ``vy``, ``heading``, ``speed``: the team's estimate with
#: ``[tracking]``, otherwise the truth; None without a target),
#: ``leaders`` (``x1``, ``y1``, ``x2``, ``y2``, ``frame_angle``),
#: ``sensing_range`` (m: the sensor's far range, inf without a sensor) and
#: ``neighbours``: for each agent an int64 array of the live agents within
#: ``sensing_range`` of it, in index order (None when the range is
#: infinite: everyone sees everyone). Agent i should use row i, the target,
#: the leaders and its neighbours' rows only.
ControllerView = dict

#: A controller: any callable ``view -> (N, 2)`` array of (ω rad/s, u m/s²),
#: or an object with ``reset(world, seed)`` (called once before the run)
#: and ``__call__(view)``. Its commands go through the world's period,
#: latency, safety filter, limits, grip and actuators as the law's do. An
#: exception it raises, or a result of another shape or not finite, stops
#: the run and is raised by the call that stepped.
Controller = Callable[[ControllerView], npt.ArrayLike]

def run(
    world: World,
    plant: str = "physics",
    seed: Optional[int] = None,
    duration: Optional[float] = None,
    trajectory: bool = True,
    progress: Optional[Callable[[float], Optional[bool]]] = None,
    controller: Optional[Controller] = None,
    mcap: bool = False,
) -> Run:
    """Runs ``world`` on ``plant`` (``"physics"`` or ``"kinematic"``), as
    ``vigil run``, driven by ``controller`` in place of the world's law when
    given (summary ``controller``: ``"python"``; ``"law"`` otherwise); with
    ``mcap``, it also records run.mcap for ``Run.write(dir, mcap=True)``. The
    GIL is released while it runs (a controller takes it back at its
    ticks); ``progress`` is called with the fraction done every 64 steps
    (return False to stop: RunError); Ctrl-C raises KeyboardInterrupt within
    64 steps."""

class Simulation:
    """A world stepped from Python, for your own controllers."""

    def __init__(
        self,
        world: World,
        plant: str = "physics",
        trajectory: bool = False,
        controller: Optional[Controller] = None,
    ) -> None:
        """``controller`` drives every ``step()`` without commands and
        ``run()`` in place of the world's law (a ``step(commands)`` still
        calls it at its ticks, as the law's stage still runs, and uses your
        commands). With ``trajectory=True`` the
        run keeps its files for ``result()`` (trajectory, figure, replay);
        without, only its metrics (cheapest, e.g. for learning)."""
    @property
    def time(self) -> float:
        """Simulated time, s."""
    @property
    def steps(self) -> int: ...
    def __len__(self) -> int:
        """Number of agents."""
    def state(self) -> dict[str, Any]:
        """Now: ``x``, ``y``, ``theta`` (rad), ``v`` (m/s), ``omega``
        (rad/s) as float64 arrays of shape (N,); ``target``: a dict
        (``x``, ``y``, ``vx``, ``vy``, ``heading``, ``speed``) or None; ``leaders``: a dict
        (``x1``, ``y1``, ``x2``, ``y2``, ``frame_angle``)."""
    def law_commands(self) -> npt.NDArray[np.float64]:
        """The paper's law (eq. 5) for every agent now, before the limits:
        an (N, 2) array of (ω rad/s, u m/s²)."""
    def step(self, commands: Optional[npt.ArrayLike] = None) -> None:
        """One step of dt: the law (None), or an (N, 2) array of (ω, u)
        through the same limits, safety filter and actuators. Passing
        ``law_commands()`` back gives ``vigil.run``'s results exactly only
        in worlds without a controller period, latency or self-noise: with
        those, the law's clock and noise sit between the law and the plant,
        and your commands replace that whole chain."""
    def run(self, steps: int) -> None:
        """``steps`` steps under the law (or your controller), without the
        GIL (a Python controller holds it)."""
    def summary(self) -> dict[str, Any]:
        """The metrics so far (summary.json's metric keys)."""
    @property
    def covered(self) -> Optional[bool]:
        """Whether some footprint held the target after the last step (None:
        no target or no sensor)."""
    @property
    def contacts(self) -> int:
        """Contacts that started in the last step."""
    def view(self) -> ControllerView:
        """What a controller would be given now (the truth, no noise)."""
    def observe(self, neighbours: int = 4) -> npt.NDArray[np.float32]:
        """Every agent's observation now: (N, 11 + 5·neighbours) float32,
        ``vigil.env``'s layout."""
    def reward(self, contact_penalty: float = 1.0) -> float:
        """The team's reward for the last step (``vigil.env``'s)."""
    @property
    def alive(self) -> npt.NDArray[np.bool_]:
        """Which agents are alive now."""
    def result(self) -> Run:
        """Ends the run (no step after it) and returns it as ``vigil.run``
        does: ``summary`` (``controller``: ``"law"``, or ``"python"`` once a
        controller of yours or commands other than ``law_commands()`` drove
        a step), ``figure_svg()``, ``replay_html()`` and, with
        ``trajectory=True``, ``trajectory`` and ``write(dir)``. Stepped to
        the world's duration with the law (or ``law_commands()`` passed
        back, in worlds without period, latency or noise) its files equal
        ``vigil run --out``'s byte for byte, the timing keys of summary.json
        aside."""

def plan(
    world: Optional[World] = None,
    *,
    fov_deg: Optional[float] = None,
    speed_min: Optional[float] = None,
    speed_max: Optional[float] = None,
    axis_deg: Optional[float] = None,
    radius: Optional[float] = None,
    spin_deg_s: Optional[float] = None,
    target_speed: Optional[float] = None,
) -> dict[str, Any]:
    """``vigil plan --json``: from a world, or from the flags given (the
    CLI's ``--fov-deg``, ``--speed-min``, … with ``_`` for ``-``)."""

def sweep(
    study: str,
    out: Optional[str] = None,
    jobs: Optional[int] = None,
    controller: Optional[Union[Controller, str]] = None,
    resume: bool = False,
    shard: Optional[str] = None,
) -> Any:
    """``vigil sweep STUDY --out OUT``: runs.csv as a dict of NumPy arrays
    (float64 for numbers, str for text; a pandas DataFrame when pandas is
    installed); None for a ``shard`` ("K/N": its journal only, in
    OUT/shard-K). Without ``out`` the files go to a temporary folder. The
    sweep runs without the GIL; Ctrl-C stops it within a run's next check
    (its journal keeps the finished runs: ``resume=True`` goes on) and
    raises KeyboardInterrupt. With ``controller`` (a callable, an object
    with ``reset``, or ``"module:callable"``) every run is driven by it on
    ``jobs`` worker processes (``python -m vigil.worker``); it must be
    importable by name or picklable (ValueError otherwise, before any
    run), and the journal names it."""
