"""The Python package's targets, measured: `import itersteer`, the per-call
overhead of `itersteer.plan` over the Rust planner, and a run of the
S-curve with the Python MTC supervisor against the built-in one.

    .venv/bin/python benches/python_package.py   # the package installed (pip install .)

The Rust planner's own time for the same plan is criterion's
`examples/cold_sparse_smoothed/ex1/ts=0.01` (`cargo bench --bench planner`).
Wall-clock figures: medians of repeated measurements on an idle machine.
"""

import statistics
import subprocess
import sys
import time
import timeit
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "examples/python"))


def import_time():
    code = "import time; t = time.perf_counter(); import itersteer; print(time.perf_counter() - t)"
    runs = [float(subprocess.check_output([sys.executable, "-c", code])) for _ in range(10)]
    return statistics.median(runs)


def plan_time():
    import itersteer

    call = lambda: itersteer.plan(2.0, v_max=0.65, a_max=0.5, j_max=0.5, ts=0.01)
    call()
    runs = timeit.repeat(call, number=2000, repeat=7)
    return min(runs) / 2000


def run_times():
    import itersteer
    from mtc_supervisor import MtcSupervisor

    world = itersteer.World.default()
    built_in, python = [], []
    for _ in range(5):
        t = time.perf_counter()
        itersteer.run(world)
        built_in.append(time.perf_counter() - t)
        t = time.perf_counter()
        itersteer.run(world, supervisor=MtcSupervisor())
        python.append(time.perf_counter() - t)
    return statistics.median(built_in), statistics.median(python)


if __name__ == "__main__":
    print(f"import itersteer          {import_time() * 1e3:8.1f} ms")
    print(f"itersteer.plan, example 1 {plan_time() * 1e6:8.1f} µs per call")
    built_in, python = run_times()
    print(f"S-curve, built-in MTC     {built_in * 1e3:8.1f} ms")
    print(f"S-curve, Python MTC       {python * 1e3:8.1f} ms ({python / built_in:.2f}x)")
