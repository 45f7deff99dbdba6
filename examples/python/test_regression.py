"""A regression suite to copy: every world of yours does what it expects,
under the shipped supervisor and under yours, and the planner keeps its
promises. Run with `pytest examples/python` (the package installed)."""

from pathlib import Path

import numpy as np
import pytest

import itersteer
from mtc_supervisor import MtcSupervisor

WORLDS = sorted(str(p) for p in (Path(__file__).parents[2] / "worlds").glob("*.toml"))
REGRESSION = ["s_curve", "noisy_sensors", "push_recovery", "wall_across_path"]


@pytest.mark.parametrize("name", REGRESSION)
def test_world_does_what_it_expects(name):
    world = itersteer.World.load(f"worlds/{name}.toml")
    run = itersteer.run(world)
    assert run.passed, [c for c in run.checks if not c.passed]


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_my_supervisor_passes_the_s_curve_at_every_seed(seed):
    run = itersteer.run(itersteer.World.default(), seed=seed, supervisor=MtcSupervisor())
    assert run.verdict is itersteer.Verdict.PASS, run.error or [c for c in run.checks if not c.passed]
    jerk = run.series()["j"]
    assert np.max(np.abs(jerk)) <= run.summary["jerk"]["limit"] * 1.02 + 1e-9


def test_every_shipped_world_loads():
    assert len(WORLDS) > 5
    for path in WORLDS:
        assert itersteer.World.load(path).name


def test_planner_reaches_the_goal_within_its_limits():
    plan = itersteer.plan(2.0, v_max=0.65, a_max=0.5, j_max=0.5, ts=0.01)
    assert plan.s[-1] == pytest.approx(2.0, abs=1e-6)
    assert np.all(plan.v <= 0.65 + 1e-9) and np.all(np.abs(plan.a) <= 0.5 + 1e-9)
    assert np.all(np.abs(plan.j) <= 0.5 * (1 + 1e-12))
