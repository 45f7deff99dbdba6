#!/usr/bin/env bash
# The README's Rerun screenshot, headless: runs WORLD, converts the recording
# with Rerun's importer onto duration timelines, writes the default blueprint
# and has the Rerun viewer render it under Xvfb with Mesa's software Vulkan
# driver (Debian: xvfb, mesa-vulkan-drivers, xdotool).
#
# Usage: scripts/rerun_screenshot.sh WORLD OUT.png [EYE | default]
#   EYE: X,Y,Z,TX,TY,TZ for the top view's camera (see rerun_blueprint.py).
#   default: what `rerun FILE.mcap` shows with no setup (Rerun's own
#   layout, timestamp timelines), at the end of the run.
# Needs target/release/itersteer and the test environment's rerun-sdk
# (bash tests/python/setup.sh target/python-venv).
set -euo pipefail
cd "$(dirname "$0")/.."
world="$1" out="$2" eye="${3:-}"
venv=target/python-venv
work="$(mktemp -d)"
trap 'kill "${xvfb:-0}" 2>/dev/null || true; rm -rf "$work"' EXIT
target/release/itersteer run "$world" --quiet --out "$work/run.mcap"
if [ "$eye" = default ]; then
    "$venv/bin/rerun" mcap convert --application-id itersteer \
        "$work/run.mcap" -o "$work/run.rrd" 2>/dev/null
    "$venv/bin/python" -c 'import sys, rerun.blueprint as rrb
rrb.Blueprint(rrb.TimePanel(play_state="following"), auto_views=True,
              auto_layout=True).save("itersteer", sys.argv[1])' "$work/itersteer.rbl"
else
    "$venv/bin/rerun" mcap convert --timeline-type duration --application-id itersteer \
        "$work/run.mcap" -o "$work/run.rrd" 2>/dev/null
    "$venv/bin/python" scripts/rerun_blueprint.py "$work/itersteer.rbl" itersteer --at-end \
        ${eye:+--eye "$eye"}
fi
# A screen larger than the window, and the pointer off the window, so that
# no hover tooltip lands in the picture.
Xvfb :77 -screen 0 3840x2400x24 >/dev/null 2>&1 & xvfb=$!
sleep 1
DISPLAY=:77 xdotool mousemove 3830 2390
# RUST_LOG=error keeps the viewer's warnings (software rendering) out of
# its notification toasts; a fresh state directory keeps old layouts out.
HOME="$work" DISPLAY=:77 RUST_LOG=error "$venv/bin/rerun" "$work/run.rrd" "$work/itersteer.rbl" \
    --screenshot-to "$out" --window-size 1600x1000
echo "wrote $out"
