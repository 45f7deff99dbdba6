"""A supervisor written in Python, in the loop: judged like any other,
its failures an ERROR with the traceback's last line, never a crash."""

import inspect
import math
import sys

import numpy as np
import pytest

import itersteer
from conftest import ROOT

sys.path.insert(0, str(ROOT / "examples/python"))
from mtc_supervisor import MtcSupervisor  # noqa: E402
from trapezoid_supervisor import TrapezoidSupervisor  # noqa: E402


def test_python_mtc_supervisor_is_within_one_percent_of_the_rust_one():
    world = itersteer.World.default()
    rust = itersteer.run(world)
    python = itersteer.run(world, supervisor=MtcSupervisor())
    assert python.verdict is itersteer.Verdict.PASS
    assert all(c.passed for c in python.checks), [c for c in python.checks if not c.passed]
    assert python.summary["outcome"]["kind"] == "goal_reached"
    ratio = python.summary["duration"] / rust.summary["duration"]
    assert 0.99 <= ratio <= 1.01, ratio


def test_trapezoid_baseline_reaches_the_goal_later_than_mtc():
    world = itersteer.World.default()
    trapezoid = itersteer.run(world, supervisor=TrapezoidSupervisor())
    assert trapezoid.verdict is itersteer.Verdict.PASS
    assert trapezoid.summary["duration"] > itersteer.run(world).summary["duration"] * 1.1


class Counting:
    """Replans once from rest with the planner, then keeps that plan."""

    period = 0.5

    def __init__(self):
        self.states = []

    def replan(self, t, state):
        self.states.append(state)
        if len(self.states) > 1:
            return None
        return MtcSupervisor().replan(t, state)


def test_state_holds_what_a_supervisor_plans_from():
    world = itersteer.World.default()
    supervisor = Counting()
    run = itersteer.run(world, supervisor=supervisor)
    first = supervisor.states[0]
    assert (first.t, first.s, first.v, first.a) == (0.0, 0.0, 0.0, 0.0)
    assert first.remaining == pytest.approx(world.goal_s)
    assert first.ts == 0.02 and (first.vf, first.af) == (0.0, 0.0)
    limits = world.limits
    assert {k: getattr(first.limits, k) for k in limits} == limits
    assert first.caps.shape[1] == 2 and first.caps[0, 0] == 0.0
    assert np.all(first.caps[:, 1] <= limits["v_max"]) and np.all(np.diff(first.caps[:, 0]) > 0)
    later = supervisor.states[5]
    assert later.t == pytest.approx(2.5) and later.s > 0.5
    assert later.s + later.remaining == pytest.approx(world.goal_s)
    assert later.caps[0, 0] == 0.0  # arc length from here
    x, y, theta = later.pose
    assert math.hypot(x, y) > 0.1 and all(math.isfinite(q) for q in later.pose)
    kept = [r for r in run.replans if r["outcome"] == "kept"]
    assert len(kept) == len(supervisor.states) - 1 == run.summary["kept_plans"]


def test_due_decides_when_to_replan():
    class Once:
        def __init__(self):
            self.asked = 0

        def due(self, t, state):
            self.asked += 1
            return t == 0.0

        def replan(self, t, state):
            return MtcSupervisor().replan(t, state)

    supervisor = Once()
    run = itersteer.run(itersteer.World.default(), supervisor=supervisor)
    assert [r["t"] for r in run.replans] == [0.0]
    assert supervisor.asked == len(run.series()["t"])


def raising_replan_line():
    return inspect.getsourcelines(Raising.replan)[1] + 1


class Raising:
    period = 0.2

    def replan(self, t, state):
        return 1 / 0 if t > 1.0 else MtcSupervisor().replan(t, state)


def test_an_exception_in_replan_ends_the_run_as_error():
    run = itersteer.run(itersteer.World.default(), supervisor=Raising())
    assert run.verdict is itersteer.Verdict.ERROR and not run.passed
    where = f'File "{__file__}", line {raising_replan_line()}, in replan'
    assert run.error == f"replan: ZeroDivisionError: division by zero ({where})"
    assert run.summary["outcome"] == {"kind": "supervisor_failed", "time": pytest.approx(1.2)}
    assert run.summary["supervisor_error"] == run.error


@pytest.mark.parametrize(
    "profile, message",
    [
        (dict(t=[0, 0.1, 0.05], v=[0, 0, 0], a=[0, 0, 0]), "profile.t[2] = 0.05: must be above t[1] = 0.1"),
        (dict(t=[0, 0.1, 0.2], v=[0, math.nan, 0], a=[0, 0, 0]), "profile.v[1] = NaN: must be finite"),
        (dict(t=[0, 0.1], v=[0, 0, 0], a=[0, 0, 0]), "profile: t, v and a must have the same length, got 2, 3 and 3"),
        (dict(t=[0.1, 0.2], v=[0, 0], a=[0, 0]), "profile.t[0] = 0.1: must be 0 (time from now)"),
        (dict(t=[0], v=[0], a=[0]), "profile: needs at least two samples, got 1"),
        (
            dict(t=[0, 0.1, 0.3], v=[0, 0, 0], a=[0, 0, 0]),
            "profile.t: must be uniformly spaced, but t[2] - t[1] = 0.19999999999999998 s against t[1] - t[0] = 0.1 s",
        ),
    ],
)
def test_a_malformed_profile_names_what_is_wrong(profile, message):
    with pytest.raises(ValueError) as raised:
        itersteer.Profile(**profile)
    assert str(raised.value) == message


def test_a_replan_returning_something_else_is_an_error():
    class Wrong:
        period = 0.2

        def replan(self, t, state):
            return "fast"

    run = itersteer.run(itersteer.World.default(), supervisor=Wrong())
    assert run.verdict is itersteer.Verdict.ERROR
    assert run.error == "replan returned a str: expected an itersteer.Plan, an itersteer.Profile or None"


@pytest.mark.parametrize(
    "supervisor, message",
    [
        (object(), "supervisor: needs a replan(t, state) method"),
        (type("NoPeriod", (), {"replan": lambda self, t, s: None})(), "supervisor: needs a period (s) or a due(t, state) method"),
        (type("Zero", (), {"period": 0.0, "replan": lambda self, t, s: None})(), "supervisor.period = 0: must be a positive number of seconds"),
    ],
)
def test_a_supervisor_without_what_the_loop_needs_is_refused(supervisor, message):
    with pytest.raises(ValueError) as raised:
        itersteer.run(itersteer.World.default(), supervisor=supervisor)
    assert str(raised.value) == message


def test_a_python_supervisor_run_records_like_any_other(tmp_path):
    out = tmp_path / "python.mcap"
    run = itersteer.run(itersteer.World.default(), supervisor=MtcSupervisor(), out=out)
    recording = itersteer.read(out)
    planned = [r["t"] for r in recording.replans if r["outcome"] == "planned"]
    assert planned == pytest.approx([r["t"] for r in run.replans if r["outcome"] == "planned"])
    assert recording.metadata["summary"]["verdict"] == "PASS"
