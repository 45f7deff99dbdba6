"""itersteer.plan: the CLI's profile to the bit, its fields, its errors."""

import math

import numpy as np
import pytest

import itersteer
from conftest import cli, cli_json

LIMITS = dict(v_max=0.65, a_max=0.5, j_max=0.5, ts=0.01)


def cli_plan(distance, v0=0.0, a0=0.0, vf=0.0, af=0.0, extra=()):
    return cli_json(
        "plan", "--start", f"0,{v0!r},{a0!r}", "--goal", f"{distance!r},{vf!r},{af!r}",
        "--v-max", LIMITS["v_max"], "--a-max", LIMITS["a_max"], "--j-max", LIMITS["j_max"],
        "--ts", LIMITS["ts"], "--format", "json", *extra,
    )


def assert_same_profile(plan, reference):
    for name in "tsvaj":
        ours, theirs = getattr(plan, name), np.array(reference["profile"][name])
        assert ours.dtype == np.float64 and ours.shape == theirs.shape, name
        assert np.array_equal(ours, theirs), f"{name} differs at {np.flatnonzero(ours != theirs)[:5]}"


@pytest.mark.parametrize(
    "state, extra, kwargs",
    [
        ((2.0,), (), {}),
        ((3.0, 0.2, 0.1, 0.3, -0.05), (), dict(v0=0.2, a0=0.1, vf=0.3, af=-0.05)),
        ((2.5,), ("--method", "lp"), dict(method="lp")),
        ((2.5,), ("--continuous-limit", "--step-gap", "3"), dict(continuous_limit=True, step_gap=3)),
        ((2.0,), ("--v-min", "0", "--a-min", "-0.3"), dict(v_min=0.0, a_min=-0.3)),
        ((2.0, 0.9), (), dict(v0=0.9)),
    ],
)
def test_plan_equals_the_cli_plan_to_the_bit(state, extra, kwargs):
    reference = cli_plan(*state, extra=extra)
    plan = itersteer.plan(state[0], **LIMITS, **kwargs)
    assert_same_profile(plan, reference)
    for field in ("kf_star", "steps", "tf", "lp_solves", "recovery"):
        assert getattr(plan, field) == reference[field], field
    assert len(plan) == len(reference["profile"]["t"])


def test_plan_of_example_one_takes_538_steps_without_an_lp():
    plan = itersteer.plan(2.0, **LIMITS)
    assert (plan.kf_star, plan.steps, plan.lp_solves, plan.recovery) == (538, 538, 0, None)
    assert plan.tf == pytest.approx(5.38)
    assert plan.s[-1] == pytest.approx(2.0, abs=1e-6) and abs(plan.v[-1]) < 1e-6
    assert np.all(np.abs(plan.j) <= LIMITS["j_max"] * (1 + 1e-12))


def test_plan_from_above_the_limits_reports_its_recovery():
    plan = itersteer.plan(2.0, **LIMITS, v0=0.9)
    assert plan.recovery["cause"]["condition"] == "start.v <= limits.v_max"
    assert plan.recovery["excess"]["v_above_max"] == pytest.approx(0.25)
    assert plan.steps == plan.kf_star + plan.recovery["steps"]


def test_plan_under_caps_equals_the_cli_cap_file(tmp_path):
    caps = np.array([[0.0, 0.6], [1.0, 0.3], [1.8, 0.6]])
    path = tmp_path / "caps.csv"
    path.write_text("s,v_cap\n" + "".join(f"{float(s)!r},{float(v)!r}\n" for s, v in caps))
    for join, flags in ((True, ()), (False, ("--no-join",))):
        reference = cli_plan(3.0, extra=("--cap-file", path, *flags))
        plan = itersteer.plan(3.0, **LIMITS, caps=caps, join=join)
        assert_same_profile(plan, reference)
        assert (plan.steps, plan.tf, plan.lp_solves) == (
            reference["steps"], reference["tf"], reference["lp_solves"]
        )
        cap_at = caps[np.searchsorted(caps[:, 0], plan.s, side="right") - 1, 1]
        assert np.all(plan.v <= cap_at + 1e-3)


def test_plan_arrays_are_read_only():
    plan = itersteer.plan(2.0, **LIMITS)
    with pytest.raises(ValueError, match="read-only"):
        plan.v[0] = 1.0


@pytest.mark.parametrize(
    "kwargs, error, message",
    [
        (dict(v_max=-1.0), ValueError, "invalid limits.v_max = -1: must be positive"),
        (dict(distance=math.nan), ValueError, "invalid goal.s = NaN: must be a finite number"),
        (dict(method="fast"), ValueError, "method = 'fast': must be 'certified' or 'lp'"),
        (dict(formulation="qp"), ValueError, "formulation = 'qp': must be 'sparse' or 'dense'"),
        (
            dict(caps=np.zeros((2, 3))),
            ValueError,
            "caps: expected an (n, 2) array of s, v_cap rows, got shape (2, 3)",
        ),
        (
            dict(caps=np.array([[0.0, 0.5], [1.0, -1.0]])),
            ValueError,
            "invalid caps[1].v_cap = -1: must be a positive speed",
        ),
        (
            dict(v0=0.9, recovery=False),
            ValueError,
            "start state violates start.v <= limits.v_max: v0 = 0.9 exceeds its bound 0.65, and recovery is disabled",
        ),
        (
            dict(max_steps=10),
            itersteer.PlanError,
            "no feasible horizon: settings.max_steps = 10 steps (0.1 s at Ts = 0.01 s) is below the 538 steps that the limits need at least",
        ),
    ],
)
def test_plan_errors_carry_the_library_message(kwargs, error, message):
    args = dict(LIMITS, distance=2.0)
    args.update(kwargs)
    distance = args.pop("distance")
    with pytest.raises(error) as raised:
        itersteer.plan(distance, **args)
    assert str(raised.value) == message
    assert type(raised.value) is error


def test_plan_error_is_the_cli_error():
    done = cli("plan", "--start", "0,0,0", "--goal", "2,0,0", "--v-max", "-1", "--a-max", "0.5",
               "--j-max", "0.5", "--ts", "0.01", check=False)
    assert done.returncode != 0
    with pytest.raises(ValueError) as raised:
        itersteer.plan(2.0, **dict(LIMITS, v_max=-1.0))
    assert str(raised.value) in done.stderr
