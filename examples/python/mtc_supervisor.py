"""The MTC supervisor, written in Python: every replan period, plan the
minimum-time profile from the measured state to the goal under the world's
speed caps, and hand it to the tracking controller.

    python examples/python/mtc_supervisor.py [world.toml]
"""

import sys

import itersteer


class MtcSupervisor:
    period = 0.2  # s between replans; none on the final approach

    def replan(self, t, state):
        limits = state.limits
        return itersteer.plan(
            state.remaining,
            v_max=limits.v_max, v_min=limits.v_min,
            a_max=limits.a_max, a_min=limits.a_min, j_max=limits.j_max,
            ts=state.ts, v0=state.v, a0=state.a, vf=state.vf, af=state.af,
            caps=state.caps, join=False,  # one leg per cap: no windowed LPs
        )


if __name__ == "__main__":
    world = itersteer.World.load(sys.argv[1]) if len(sys.argv) > 1 else itersteer.World.default()
    run = itersteer.run(world, supervisor=MtcSupervisor())
    print(run.verdict, run.summary["duration"], "s,", len(run.replans), "replans")
    sys.exit(0 if run.passed else 3)
