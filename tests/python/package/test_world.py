"""itersteer.World: loading, overrides with --set's messages, TOML back."""

import pytest

import itersteer
from conftest import ROOT, cli


def test_default_world_is_the_embedded_s_curve():
    world = itersteer.World.default()
    assert world.name == "s-curve"
    assert world.to_toml() == (ROOT / "worlds/s_curve.toml").read_text()
    assert world.limits == {"v_max": 0.8, "v_min": 0.0, "a_max": 0.5, "a_min": -0.5, "j_max": 1.0}


def test_load_and_from_toml_give_the_same_world():
    text = (ROOT / "worlds/noisy_sensors.toml").read_text()
    loaded = itersteer.World.load("worlds/noisy_sensors.toml")
    parsed = itersteer.World.from_toml(text, name="noisy.toml")
    assert loaded.name == parsed.name and loaded.to_toml() == parsed.to_toml() == text
    assert (loaded.file, parsed.file) == ("worlds/noisy_sensors.toml", "noisy.toml")
    assert loaded.seed == parsed.seed and loaded.goal_s == parsed.goal_s


def test_with_overrides_returns_a_changed_copy():
    world = itersteer.World.default()
    changed = world.with_overrides({"supervisor.replan_period": 0.1, "supervisor.kind": "trapezoid"})
    assert "replan_period = 0.1" in changed.to_toml()
    assert 'kind = "trapezoid"' in changed.to_toml()
    assert world.to_toml() == (ROOT / "worlds/s_curve.toml").read_text()
    assert changed.file == "<embedded>/s_curve.toml (with --set supervisor.replan_period=0.1 --set supervisor.kind=trapezoid)"
    # A later override of the same field replaces the earlier one.
    again = changed.with_overrides({"supervisor.replan_period": 0.3})
    assert "replan_period = 0.3" in again.to_toml() and 'kind = "trapezoid"' in again.to_toml()


def test_an_override_is_validated_with_the_message_of_set():
    with pytest.raises(ValueError) as raised:
        itersteer.World.load("worlds/s_curve.toml").with_overrides({"supervisor.replan_period": -1})
    message = "worlds/s_curve.toml (with --set supervisor.replan_period=-1):32: supervisor.replan_period = -1: must be positive"
    assert str(raised.value) == message
    done = cli("run", "worlds/s_curve.toml", "--set", "supervisor.replan_period=-1", check=False)
    assert done.returncode != 0 and message in done.stderr


@pytest.mark.parametrize(
    "value, message",
    [
        ({"supervisor.nope": 1}, "<embedded>/s_curve.toml (with --set supervisor.nope=1):36:1: in [supervisor]: unknown field `nope`, expected one of `kind`, `replan_period`, `ts`, `min_replan_distance`, `horizon_sampling`, `gains`"),
        ({"supervisor.ts": object()}, "override supervisor.ts: a value of type object: give a bool, a number, a string or a list"),
    ],
)
def test_bad_overrides_name_the_field(value, message):
    with pytest.raises(ValueError) as raised:
        itersteer.World.default().with_overrides(value)
    assert str(raised.value) == message


def test_malformed_world_text_names_file_line_and_column():
    with pytest.raises(ValueError) as raised:
        itersteer.World.from_toml("name = 3")
    assert str(raised.value) == "<string>:1:8: invalid type: integer `3`, expected a string"


def test_a_missing_world_file_is_an_os_error():
    with pytest.raises(OSError) as raised:
        itersteer.World.load("worlds/nope.toml")
    assert str(raised.value) == "worlds/nope.toml: cannot read the world file: No such file or directory (os error 2)"
