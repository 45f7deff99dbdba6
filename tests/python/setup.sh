#!/usr/bin/env bash
# Creates the virtual environment of the independent MCAP reader
# (requirements.txt, pinned) at $1, default target/python-venv. Does nothing
# when it exists with the same requirements. Needs python3 and PyPI.
# Safe to run from several processes at once.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
venv="${1:-$here/../../target/python-venv}"
stamp="$venv/.requirements.txt"
# Tests run in parallel processes (cargo-nextest): the first to come makes
# the environment while the others wait for it, then find it made.
mkdir -p "$(dirname "$venv")"
exec 9>"$venv.lock"
flock 9
if [ -x "$venv/bin/python" ] && cmp -s "$here/requirements.txt" "$stamp"; then
    exit 0
fi
rm -rf "$venv"
python3 -m venv "$venv"
# --no-compile: the tests import a small part of these packages, and Python
# compiles what they import on first use; compiling all of them up front
# took 14 of the 33 s here.
"$venv/bin/pip" install --quiet --no-compile --disable-pip-version-check --no-input \
    -r "$here/requirements.txt"
cp "$here/requirements.txt" "$stamp"
