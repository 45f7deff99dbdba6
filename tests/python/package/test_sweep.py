"""itersteer.sweep: the CLI's results, the runs table as DataFrames."""

import json

import numpy as np
import pyarrow.parquet as pq
import pytest

import itersteer
from conftest import cli

WORLDS = ["worlds/s_curve.toml", "worlds/wall_across_path.toml"]


@pytest.fixture(scope="module")
def swept(tmp_path_factory):
    ours = tmp_path_factory.mktemp("py")
    theirs = tmp_path_factory.mktemp("cli")
    results = itersteer.sweep(WORLDS, seeds=[1, 2], sets={"supervisor.replan_period": [0.2, 0.25]}, jobs=2, out=ours)
    cli("sweep", *WORLDS, "--seeds", "1,2", "--set", "supervisor.replan_period=0.2,0.25",
        "--jobs", "2", "--out", theirs, "--quiet", check=False)
    return results, ours, theirs


def test_sweep_writes_the_results_the_cli_writes(swept):
    results, ours, theirs = swept
    mine = json.loads((ours / "results.json").read_text())
    cli_results = json.loads((theirs / "results.json").read_text())
    assert json.loads(results.to_json()) == mine
    strip = lambda results: [{k: v for k, v in c.items() if k != "mcap"} for c in results["cases"]]
    assert strip(mine) == strip(cli_results)
    assert len(results) == 8 == mine["total_cases"]


def test_sweep_dataframes_are_the_runs_table(swept):
    results, ours, _ = swept
    table = pq.read_table(ours / "runs.parquet")
    arrow = results.to_arrow()
    provenance = {"commit", "commit_time"}
    names = [n for n in table.column_names if n not in provenance]
    assert [n for n in arrow.column_names if n not in provenance] == names
    for name in names:
        assert arrow.column(name).to_pylist() == table.column(name).to_pylist(), name
    pandas, polars = results.to_pandas(), results.to_polars()
    assert list(pandas.columns) == arrow.column_names == polars.columns
    cases = json.loads(results.to_json())["cases"]
    assert list(pandas["verdict"]) == [c["verdict"] for c in cases]
    assert list(polars["duration_s"]) == [c["duration"] for c in cases]
    assert list(pandas["seed"]) == [c["seed"] for c in cases]


def test_sweep_says_which_runs_failed(swept):
    results, _, _ = swept
    assert results.passed  # the wall's failure is expected
    assert results.failed_runs() == []
    strict = itersteer.sweep("worlds/s_curve.toml", sets={"criteria.max_cross_track_error": 1e-4})
    assert not strict.passed
    failed = strict.failed_runs()
    assert [f["verdict"] for f in failed] == ["FAIL"]
    assert failed[0]["failed_checks"] == ["max_cross_track_error"]


def test_sweep_with_a_python_supervisor_runs_each_world_on_this_thread():
    import sys
    from conftest import ROOT
    sys.path.insert(0, str(ROOT / "examples/python"))
    from mtc_supervisor import MtcSupervisor

    results = itersteer.sweep("worlds/s_curve.toml", seeds=[1, 2], supervisor=MtcSupervisor())
    frame = results.to_pandas()
    assert list(frame["verdict"]) == ["PASS", "PASS"] and results.passed


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(jobs=0), "jobs = 0: needs at least one job"),
        (dict(seeds="x"), "--seeds x: `x` is not a whole number"),
        (dict(record="some", out="logs/never"), "record = 'some': must be 'none', 'failed' or 'all'"),
    ],
)
def test_sweep_errors_carry_the_library_message(kwargs, message):
    with pytest.raises(ValueError) as raised:
        itersteer.sweep("worlds/s_curve.toml", **kwargs)
    assert str(raised.value) == message
