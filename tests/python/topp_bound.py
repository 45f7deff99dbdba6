"""The no-jerk time-optimal bound of tests/it/no_jerk_bound.rs, computed by toppra.

Reads the speed profile CSV of `itersteer check --bound-profile` (columns
`s,cap,speed`: m, m/s, m/s) and the acceleration limits, and prints the
time that toppra's reachability algorithm finds for the path parameter
`s` itself (a one-joint path q(s) = s) under the varying velocity cap and
the acceleration limits, from the start to the goal velocity:

    python topp_bound.py BOUND_PROFILE.csv A_MIN A_MAX V_START V_GOAL GRIDPOINTS
"""

import csv
import json
import sys

import numpy as np
import toppra
import toppra.algorithm
import toppra.constraint


def main() -> None:
    path, a_min, a_max, v_start, v_goal, gridpoints = sys.argv[1:7]
    with open(path, newline="") as f:
        rows = [(float(r["s"]), float(r["cap"])) for r in csv.DictReader(f)]
    s = np.array([r[0] for r in rows])
    cap = np.array([r[1] for r in rows])
    s0, s1 = s[0], s[-1]
    geometric = toppra.SplineInterpolator([s0, 0.5 * (s0 + s1), s1], [[s0], [0.5 * (s0 + s1)], [s1]])
    velocity = toppra.constraint.JointVelocityConstraintVarying(
        lambda x: np.array([[-np.interp(x, s, cap), np.interp(x, s, cap)]])
    )
    acceleration = toppra.constraint.JointAccelerationConstraint(
        np.array([[float(a_min), float(a_max)]])
    )
    grid = np.linspace(s0, s1, int(gridpoints))
    instance = toppra.algorithm.TOPPRA(
        [velocity, acceleration], geometric, gridpoints=grid, solver_wrapper="seidel"
    )
    trajectory = instance.compute_trajectory(float(v_start), float(v_goal))
    if trajectory is None:
        sys.exit("toppra found no parameterization")
    print(json.dumps({"time": float(trajectory.duration), "gridpoints": len(grid)}))


if __name__ == "__main__":
    main()
