"""itersteer.run: the CLI's summary and recording, the verdict enum, the
per-step signals and their DataFrames."""

import json

import numpy as np
import pytest

import itersteer
from conftest import cli, cli_json


def summary_of_cli(*args):
    summary = cli_json("run", *args, "--json")
    del summary["timing"]
    return summary


@pytest.mark.parametrize(
    "world, seed",
    [("worlds/s_curve.toml", None), ("worlds/noisy_sensors.toml", 7), ("worlds/wall_across_path.toml", None)],
)
def test_run_equals_the_cli_run_json(world, seed):
    flags = ("--seed", seed) if seed is not None else ()
    run = itersteer.run(itersteer.World.load(world), seed=seed)
    assert run.summary == summary_of_cli(world, *flags)
    assert set(run.timing) >= {"wall_s", "planner_total_s"}


def test_run_records_the_same_mcap_bytes_as_the_cli(tmp_path):
    ours, theirs = tmp_path / "py.mcap", tmp_path / "cli.mcap"
    run = itersteer.run(itersteer.World.load("worlds/push_recovery.toml"), out=ours)
    cli("run", "worlds/push_recovery.toml", "--out", theirs, "--quiet")
    assert run.out == ours
    assert ours.read_bytes() == theirs.read_bytes()


def test_verdict_is_the_enum_of_the_cli_names():
    passing = itersteer.run(itersteer.World.default())
    assert passing.verdict is itersteer.Verdict.PASS and passing.verdict == "PASS" and passing.passed
    expected = itersteer.run(itersteer.World.load("worlds/wall_across_path.toml"))
    assert expected.verdict is itersteer.Verdict.EXPECTED_FAIL and expected.passed
    assert [v.value for v in itersteer.Verdict] == [
        "PASS", "FAIL", "EXPECTED_FAIL", "UNEXPECTED_PASS", "INTERRUPTED", "ERROR"
    ]
    assert str(expected.verdict) == "EXPECTED_FAIL"


def test_checks_are_the_summary_checks():
    run = itersteer.run(itersteer.World.load("worlds/wall_across_path.toml"))
    rows = [(c.name, c.expected, c.actual, c.margin, c.passed, c.optional) for c in run.checks]
    summary = [
        (c["name"], c["expected"], c["actual"], c["margin"], c["passed"], c["optional"])
        for c in run.summary["checks"]
    ]
    assert rows == summary
    failed = {c.name for c in run.checks if not c.passed and not c.optional}
    assert failed == set(run.summary["failed_checks"])


def test_series_has_one_value_per_physics_step():
    world = itersteer.World.default()
    run = itersteer.run(world)
    series = run.series()
    steps = len(series["t"])
    assert all(len(column) == steps for column in series.values())
    assert np.allclose(np.diff(series["t"]), 0.001)
    assert series["t"][-1] == pytest.approx(run.summary["duration"])
    assert np.max(np.abs(series["cross_track"])) == pytest.approx(run.summary["cross_track_max"])
    assert series["s"][-1] == pytest.approx(world.goal_s, abs=0.05)
    assert {"s_est", "v_est", "a_est", "j_est", "v_ref", "heading_error", "x", "y", "theta"} <= set(series)
    planned = [r for r in run.replans if r["outcome"] == "planned"]
    assert len(planned) == run.summary["replans"]


def test_dataframes_hold_the_series():
    run = itersteer.run(itersteer.World.default())
    series = run.series()
    pandas, polars = run.to_pandas(), run.to_polars()
    assert list(pandas.columns) == list(series) == polars.columns
    for name, values in series.items():
        assert np.array_equal(pandas[name].to_numpy(), values)
        assert np.array_equal(polars[name].to_numpy(), values)


def test_same_world_and_seed_give_the_same_run():
    world = itersteer.World.load("worlds/noisy_sensors.toml")
    a, b = itersteer.run(world, seed=3), itersteer.run(world, seed=3)
    assert a.summary == b.summary
    assert all(np.array_equal(x, y) for x, y in zip(a.series().values(), b.series().values()))
    assert itersteer.run(world, seed=4).summary != a.summary
