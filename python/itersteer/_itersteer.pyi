"""Type stubs of the native module. SI units: m, s, m/s, m/s², m/s³, rad."""

import os
import pathlib
from typing import Any, Dict, Iterable, List, Mapping, Optional, Protocol, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

from . import Verdict

__version__: str

FloatArray = npt.NDArray[np.float64]
PathLike = Union[str, "os.PathLike[str]"]

class PlanError(RuntimeError):
    """The planner found no plan: no horizon up to ``max_steps`` meets every
    limit, or the solver failed. Bad input raises ``ValueError`` instead."""

class Plan:
    """A minimum-time velocity profile and how the planner found it; the
    fields are named as in ``itersteer plan --format json``."""

    t: FloatArray
    """Sample times from the start, s (read-only)."""
    s: FloatArray
    """Arc length, m."""
    v: FloatArray
    """Velocity, m/s."""
    a: FloatArray
    """Acceleration, m/s²."""
    j: FloatArray
    """Jerk held over ``[t[k], t[k+1])``, m/s³; 0 after the end."""
    kf_star: int
    """The minimum number of steps after any recovery (under caps: all steps)."""
    steps: int
    """Steps in all, recovery included."""
    tf: float
    """Duration, s."""
    lp_solves: int
    """LP solves the search took."""
    recovery: Optional[Dict[str, Any]]
    """``None``, or what the recovery from a start outside the limits did."""
    def __len__(self) -> int: ...

def plan(
    distance: float,
    *,
    v_max: float,
    a_max: float,
    j_max: float,
    ts: float,
    v0: float = 0.0,
    a0: float = 0.0,
    vf: float = 0.0,
    af: float = 0.0,
    v_min: Optional[float] = None,
    a_min: Optional[float] = None,
    caps: Optional[npt.ArrayLike] = None,
    method: str = "certified",
    formulation: str = "sparse",
    continuous_limit: bool = False,
    step_gap: int = 0,
    max_steps: Optional[int] = None,
    tolerance: Optional[float] = None,
    recovery: bool = True,
) -> Plan:
    """The minimum-time profile over ``distance`` m from ``(v0, a0)`` to
    ``(vf, af)`` under the limits, sampled every ``ts`` s; the same, to the
    bit, as ``itersteer plan --start 0,v0,a0 --goal distance,vf,af ...``.

    ``v_min`` defaults to ``-v_max`` (0 forbids reversing), ``a_min`` to
    ``-a_max``. ``caps`` is an ``(n, 2)`` float array of ``s, v_cap`` rows
    (as ``--cap-file``): the road plan under those speed caps.
    ``method``: ``"certified"`` (certificates first, the LP where they
    leave a gap) or ``"lp"`` (the paper's LP-only search). ``formulation``:
    ``"sparse"`` or ``"dense"``. ``continuous_limit`` keeps ``v_max``
    between samples too; ``step_gap`` stops at the first certified horizon
    within that many steps of the lower bound; ``max_steps`` is the largest
    horizon tried; ``tolerance`` the feasibility tolerance in each
    constraint's unit; ``recovery=False`` refuses a start outside the limits.

    Raises ``ValueError`` (bad input, named field and value) or
    ``PlanError`` (no plan)."""

class World:
    """A validated world: robot, path, obstacles, supervisor and criteria."""

    @staticmethod
    def load(path: PathLike) -> World:
        """Reads and validates a world file (``OSError``, ``ValueError``)."""
    @staticmethod
    def from_toml(text: str, name: str = "<string>") -> World:
        """Parses and validates world text; ``name`` names it in errors."""
    @staticmethod
    def default() -> World:
        """The embedded S-curve (``worlds/s_curve.toml``)."""
    def with_overrides(self, overrides: Mapping[str, Any]) -> World:
        """A changed copy, e.g. ``{"supervisor.replan_period": 0.1}``,
        validated with the messages of the CLI's ``--set``."""
    def to_toml(self) -> str:
        """The world as TOML text, overrides applied."""
    @property
    def name(self) -> str: ...
    @property
    def file(self) -> str:
        """Where it came from, with its overrides, as errors name it."""
    @property
    def seed(self) -> int:
        """Its own seed, ``sim.seed``."""
    @property
    def limits(self) -> Dict[str, float]:
        """``v_max, v_min, a_max, a_min, j_max``."""
    @property
    def goal_s(self) -> float:
        """Path length to the goal, m."""

class Limits(Protocol):
    v_max: float
    v_min: float
    a_max: float
    a_min: float
    j_max: float

class State:
    """What a Python supervisor sees at ``due`` and ``replan``."""

    t: float
    """Simulated time, s."""
    s: float
    """Estimated arc length, m."""
    v: float
    """Estimated velocity, m/s."""
    a: float
    """Estimated acceleration, m/s²."""
    sigma: Tuple[float, float, float]
    """Standard deviations of the estimated ``s, v, a`` (0 when unknown)."""
    pose: Tuple[float, float, float]
    """Estimated pose ``(x, y, theta)``, world frame."""
    remaining: float
    """Metres of path left to the goal."""
    vf: float
    """The goal's velocity, m/s."""
    af: float
    """The goal's acceleration, m/s²."""
    ts: float
    """The world's planner sampling period, s."""
    limits: Limits
    """The world's ``v_max, v_min, a_max, a_min, j_max`` as attributes."""
    caps: FloatArray
    """The speed caps ahead, ``(n, 2)`` rows of ``s`` (m from here) and
    ``v_cap`` (m/s): ready for ``plan(state.remaining, caps=state.caps)``."""

class Profile:
    """A profile by its samples: ``t`` from 0 in equal steps (s from now),
    ``v`` (m/s) and ``a`` (m/s²); ``s`` and ``j`` follow by the planner's own
    integration. ``ValueError`` names what is malformed."""

    def __init__(
        self, *, t: Sequence[float], v: Sequence[float], a: Sequence[float]
    ) -> None: ...
    t: FloatArray
    s: FloatArray
    v: FloatArray
    a: FloatArray
    j: FloatArray
    def __len__(self) -> int: ...

class Supervisor(Protocol):
    """What ``run(supervisor=...)`` takes: a ``replan`` method and either a
    ``period`` (s) or a ``due(t, state)`` method. With a period, the harness
    does not ask on the final approach, as the shipped supervisors do not.
    ``replan`` returns a ``Plan``, a ``Profile`` (both relative to now) or
    ``None`` to keep the active one. An exception ends the run as ``ERROR``."""

    def replan(self, t: float, state: State) -> Union[Plan, Profile, None]: ...

class Check:
    """One check of a run against its world's criteria."""

    name: str
    expected: str
    actual: str
    margin: float
    """Robustness margin: positive when it holds, in the check's unit."""
    passed: bool
    optional: bool
    """Reported only: it does not decide the verdict."""

class Run:
    """A finished run."""

    @property
    def verdict(self) -> Verdict: ...
    @property
    def passed(self) -> bool:
        """``PASS`` or ``EXPECTED_FAIL``: what the world expects."""
    @property
    def checks(self) -> List[Check]: ...
    @property
    def summary(self) -> Dict[str, Any]:
        """As ``itersteer run --json``, without its wall-clock ``timing``."""
    @property
    def timing(self) -> Dict[str, float]:
        """Wall-clock figures: they differ from run to run."""
    @property
    def error(self) -> Optional[str]:
        """Why the supervisor failed, for ``ERROR``."""
    @property
    def replans(self) -> List[Dict[str, Any]]:
        """``t``, ``outcome``, ``kf_star``, ``tf`` of each replan."""
    @property
    def out(self) -> Optional[pathlib.Path]:
        """The MCAP file it was recorded to."""
    def series(self) -> Dict[str, FloatArray]:
        """Per-step signals: ``t``; true ``s, v, a, j``; estimated
        ``s_est, v_est, a_est, j_est``; reference ``s_ref, v_ref, a_ref,
        j_ref``; true pose ``x, y, theta``; ``cross_track``,
        ``heading_error``, ``along_track``; ``v_command``, ``omega_command``."""
    def to_pandas(self) -> Any:
        """``series()`` as a pandas DataFrame (imports pandas only)."""
    def to_polars(self) -> Any:
        """``series()`` as a polars DataFrame (imports polars only)."""

def run(
    world: World,
    *,
    seed: Optional[int] = None,
    supervisor: Optional[Supervisor] = None,
    out: Optional[PathLike] = None,
) -> Run:
    """Runs ``world`` in closed loop to the goal, a collision or the
    time-out; ``seed`` replaces the world's own; ``supervisor`` replaces the
    world's; ``out`` records the run as ``itersteer run --out`` does, byte
    for byte. The GIL is released while Rust runs; Ctrl-C ends the run as
    ``INTERRUPTED``."""

class Results:
    """A sweep's results, a row per run."""

    @property
    def passed(self) -> bool:
        """Every run did what its world expects."""
    @property
    def out(self) -> Optional[pathlib.Path]:
        """The directory the sweep wrote into."""
    def failed_runs(self) -> List[Dict[str, Any]]:
        """The runs not as expected, each as in ``results.json``."""
    def to_json(self) -> str:
        """``results.json``'s text."""
    def to_pandas(self) -> Any:
        """The runs table (``runs.parquet``'s columns) as pandas."""
    def to_polars(self) -> Any: ...
    def to_arrow(self) -> Any: ...
    def __len__(self) -> int: ...

def sweep(
    worlds: Union[PathLike, Iterable[PathLike]],
    *,
    seeds: Union[str, Iterable[int], None] = None,
    sets: Union[Mapping[str, Any], Sequence[str], None] = None,
    jobs: Optional[int] = None,
    out: Optional[PathLike] = None,
    record: str = "failed",
    supervisor: Optional[Supervisor] = None,
) -> Results:
    """Runs every world file (a directory stands for its ``*.toml``) with
    every combination of ``sets`` (``{field: [values]}`` or ``--set``
    strings) at every seed (``"1..50"`` or integers; default each world's
    own), in parallel in Rust on ``jobs`` threads as ``itersteer sweep``
    does. ``out`` writes ``results.json``, ``runs.parquet`` and the MCAP
    files ``record`` keeps (``none``, ``failed``, ``all``). A Python
    ``supervisor`` runs one world at a time on the calling thread, a fresh
    harness for each run (the object itself is shared). Ctrl-C ends the
    sweep cleanly with what ran."""

class Recording:
    """A recorded run, as arrays per channel."""

    path: pathlib.Path
    @property
    def channels(self) -> Dict[str, Dict[str, FloatArray]]:
        """``/robot/pose``, ``/state``, ``/tracking``, ``/estimate``,
        ``/planner/timing``: a dict of columns each."""
    def __getitem__(self, topic: str) -> Dict[str, FloatArray]: ...
    @property
    def replans(self) -> List[Dict[str, Any]]: ...
    @property
    def limits(self) -> Tuple[float, float, float]: ...
    @property
    def metadata(self) -> Dict[str, Dict[str, str]]: ...
    @property
    def world(self) -> str: ...

def read(path: PathLike) -> Recording:
    """Reads an itersteer MCAP recording."""
