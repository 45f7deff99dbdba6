"""itersteer.read: a recording as arrays per channel."""

import numpy as np
import pytest

import itersteer


def test_read_gives_the_channels_of_a_run(tmp_path):
    out = tmp_path / "run.mcap"
    run = itersteer.run(itersteer.World.load("worlds/push_recovery.toml"), out=out)
    recording = itersteer.read(out)
    assert recording.world == "push-recovery" and recording.path == out
    assert set(recording.channels) == {"/robot/pose", "/state", "/tracking", "/estimate", "/planner/timing"}
    state = recording["/state"]
    assert all(len(column) == len(state["t"]) for column in state.values())
    assert np.all(np.diff(state["t"]) > 0)
    limits = itersteer.World.load("worlds/push_recovery.toml").limits
    assert recording.limits == (limits["v_max"], limits["a_max"], limits["j_max"])
    series = run.series()
    assert np.max(np.abs(state["v_true"])) == pytest.approx(np.max(np.abs(series["v"])), rel=0.05)
    tracking = recording["/tracking"]
    assert np.max(np.abs(tracking["cross_track"])) <= run.summary["cross_track_max"] + 1e-9
    kinds = [r["outcome"] for r in recording.replans]
    assert kinds == [r["outcome"] for r in run.replans]


def test_read_refuses_what_is_not_a_recording():
    with pytest.raises(ValueError) as raised:
        itersteer.read("README.md")
    assert str(raised.value) == "README.md: not an MCAP file: it does not begin with the MCAP magic bytes"


def test_a_channel_this_reader_does_not_read_is_a_key_error(tmp_path):
    out = tmp_path / "run.mcap"
    itersteer.run(itersteer.World.default(), out=out)
    with pytest.raises(KeyError) as raised:
        itersteer.read(out)["/tf"]
    assert raised.value.args[0] == "/tf: not a channel of this reader; it reads /robot/pose, /state, /tracking, /estimate, /planner/timing"
