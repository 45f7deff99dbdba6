"""Ctrl-C ends a run as INTERRUPTED and a sweep with what ran: SIGINT is
sent to a child Python process, as a terminal or a notebook's interrupt
button sends it."""

import json
import os
import subprocess
import sys

from conftest import ROOT

SWEEP = """
import json, os, signal, threading, itersteer
threading.Timer(3.0, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
results = itersteer.sweep("worlds/s_curve.toml", seeds="1..400", jobs=2)
cases = json.loads(results.to_json())["cases"]
print(json.dumps([c["verdict"] for c in cases]))
"""

RUN = """
import json, os, signal, itersteer
from mtc_supervisor import MtcSupervisor

class Interrupted(MtcSupervisor):
    def replan(self, t, state):
        if t >= 1.0:
            os.kill(os.getpid(), signal.SIGINT)
        return super().replan(t, state)

run = itersteer.run(itersteer.World.default(), supervisor=Interrupted())
print(json.dumps([run.verdict.value, run.summary["outcome"]]))
"""


def child(code):
    path = os.pathsep.join([os.environ.get("PYTHONPATH", ""), str(ROOT / "examples/python")])
    env = {**os.environ, "PYTHONPATH": path}
    done = subprocess.run([sys.executable, "-c", code], cwd=ROOT, env=env, capture_output=True,
                          text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.strip().splitlines()[-1])


def test_ctrl_c_ends_a_sweep_with_what_ran():
    verdicts = child(SWEEP)
    assert 0 < len(verdicts) < 400
    assert set(verdicts) <= {"PASS", "INTERRUPTED"} and "PASS" in verdicts


def test_ctrl_c_in_a_supervisor_ends_the_run_as_interrupted():
    verdict, outcome = child(RUN)
    assert verdict == "INTERRUPTED"
    assert outcome["kind"] == "interrupted" and 1.0 <= outcome["time"] < 1.1
