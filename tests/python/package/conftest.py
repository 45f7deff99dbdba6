"""Shared helpers of the package's suite: the CLI binary of the same build
(ITERSTEER_BIN, set by tests/it/python_package.rs) as the reference, and
the repository's root as the working directory."""

import json
import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]


def cli(*args, check=True):
    """Runs `itersteer ARGS...` and returns the finished process."""
    binary = os.environ["ITERSTEER_BIN"]
    done = subprocess.run([binary, *map(str, args)], cwd=ROOT, capture_output=True, text=True)
    if check and done.returncode != 0:
        raise AssertionError(f"itersteer {' '.join(map(str, args))}: exit {done.returncode}\n{done.stderr}")
    return done


def cli_json(*args):
    return json.loads(cli(*args).stdout)


@pytest.fixture(autouse=True)
def _at_root(monkeypatch):
    monkeypatch.chdir(ROOT)
