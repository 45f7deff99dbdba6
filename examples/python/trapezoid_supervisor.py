"""A trapezoidal baseline in Python: a speed controller simulated forward
from the measured state, its acceleration within a_max and its rate within
j_max, towards the lowest speed cap ahead, lowered to where it can still
brake to the goal at half of a_max, and a creep onto the goal: it
accelerates, cruises and brakes, as a trapezoid does, with rounded corners,
and no optimization.

    python examples/python/trapezoid_supervisor.py [world.toml]
"""

import sys

import numpy as np

import itersteer


class TrapezoidSupervisor:
    period = 0.2  # s

    def replan(self, t, state):
        lim, ts = state.limits, state.ts
        cruise = min(lim.v_max, float(np.min(state.caps[:, 1])))
        brake = 0.5 * lim.a_max  # braking planned at half the limit: room for lag
        s, v, a = 0.0, state.v, state.a
        vs, accs = [v], [a]
        while s < state.remaining - 1e-3 and len(vs) < 100_000:
            # The fastest speed that can still brake to the goal's, and a creep at the end.
            ahead = state.remaining - s - v * (lim.a_max / lim.j_max + 0.5)  # its own lag
            reach = np.sqrt(max(state.vf**2 + 2 * brake * ahead, 0.0))
            target = max(min(cruise, reach), 0.05)
            wanted = np.clip(2.0 * (target - v), -lim.a_max, lim.a_max)
            a += np.clip(wanted - a, -lim.j_max * ts, lim.j_max * ts)
            s += v * ts + a * ts * ts / 2
            v = max(v + a * ts, 0.0)
            vs.append(v)
            accs.append(a)
        vs[-1], accs[-1] = state.vf, 0.0  # at the goal at its speed; held after the end
        return itersteer.Profile(t=np.arange(len(vs)) * ts, v=np.array(vs), a=np.array(accs))


if __name__ == "__main__":
    world = itersteer.World.load(sys.argv[1]) if len(sys.argv) > 1 else itersteer.World.default()
    run = itersteer.run(world, supervisor=TrapezoidSupervisor())
    print(run.verdict, run.summary["outcome"], [c.name for c in run.checks if not c.passed])
