"""itersteer: simulation-in-the-loop navigation with the MTC minimum-time planner.

The planner, worlds, closed-loop runs, sweeps and recordings, as NumPy arrays
and DataFrames, and supervisors written in Python in the loop::

    import itersteer

    p = itersteer.plan(2.0, v_max=0.65, a_max=0.5, j_max=0.5, ts=0.01)
    run = itersteer.run(itersteer.World.default())
    assert run.verdict is itersteer.Verdict.PASS

Everything is computed by the Rust library; this package only carries it
across. SI units throughout: m, s, m/s, m/s², m/s³, rad.
"""

import enum as _enum

from ._itersteer import (
    Check,
    Plan,
    PlanError,
    Profile,
    Recording,
    Results,
    Run,
    State,
    World,
    __version__,
    plan,
    read,
    run,
    sweep,
)


class Verdict(str, _enum.Enum):
    """What a run came to; the values are the CLI's."""

    PASS = "PASS"
    """Every check that decides the verdict holds."""
    FAIL = "FAIL"
    """A check failed."""
    EXPECTED_FAIL = "EXPECTED_FAIL"
    """Exactly the world's `criteria.expected_failures` failed."""
    UNEXPECTED_PASS = "UNEXPECTED_PASS"
    """The world expects failures and none came."""
    INTERRUPTED = "INTERRUPTED"
    """Stopped (Ctrl-C) before it could be judged."""
    ERROR = "ERROR"
    """The run could not finish (a Python supervisor raised): not a verdict on it."""

    def __str__(self) -> str:
        return self.value


__all__ = [
    "Check",
    "Plan",
    "PlanError",
    "Profile",
    "Recording",
    "Results",
    "Run",
    "State",
    "Verdict",
    "World",
    "__version__",
    "plan",
    "read",
    "run",
    "sweep",
]
