"""Tests of vffnull.scenario: parsing, validation messages and overrides."""

from __future__ import annotations

import copy
import json
import math
from pathlib import Path
from typing import Any

import pytest

from vffnull.errors import ExpressionError, ScenarioError
from vffnull.scenario import (
    Scenario,
    apply_overrides,
    load_scenario,
    resolve_gain,
    scenario_from_dict,
)

VALID_TOML = """\
name = "panda_circle"
description = "A circle around two obstacles."
duration = 4.0

[robot]
example_robot = "panda"
tip = "panda_hand"
task = "xyz"
q0 = [0.0, -0.5, 0.0, -2.0, 0.0, 1.5, 0.8]
locked = { panda_finger_joint1 = 0.01 }

[reference]
position = ["0.4 + 0.1*cos(t)", "0.1*sin(t)", 0.5]

[controller]
rate_hz = 500
Ks = 20
Kp = [100.0, 100.0, 50.0]
K_theta = 5.0
Kv = [1, 1, 1, 1, 1, 1, 0]

[field]
gamma = 1.0
eta0 = 0.3
eta_min = 0.02

[[obstacles]]
name = "ball"
shape = "sphere"
radius = 0.05
position = [0.5, 0.0, "0.4 + 0.05*sin(t)"]
color = [1.0, 0.0, 0.0]

[[obstacles]]
name = "post"
shape = "cylinder"
radius = 0.03
length = 0.8
position = [0.3, -0.3, 0.4]

[external_force]
force = [0.0, 0.0, "-5*sin(t)"]

[sim]
dt = 0.0005
log_every = 4
"""

SOURCE = "scenario.toml"


def base() -> dict[str, Any]:
    """A valid scenario dictionary."""
    return {
        "name": "unit",
        "duration": 2.0,
        "robot": {"example_robot": "panda", "tip": "panda_hand", "task": "xy", "q0": [0.0] * 4},
        "reference": {"position": [0.4, "0.1*sin(t)"]},
        "controller": {"Ks": 10.0, "Kp": 100.0, "K_theta": 1.0, "Kv": 0.5},
        "field": {"gamma": 1.0, "eta0": 0.3, "eta_min": 0.02},
        "obstacles": [
            {"name": "a", "shape": "sphere", "radius": 0.1, "position": [0.5, 0.0, 0.0]},
            {"name": "b", "shape": "box", "size": [0.1, 0.2, 0.3], "position": [0, 0.5, 0]},
        ],
    }


def build(data: dict[str, Any], tmp_path: Path | None = None) -> Scenario:
    return scenario_from_dict(data, base_dir=tmp_path or Path("."), source=SOURCE)


def error_of(data: dict[str, Any], tmp_path: Path | None = None) -> str:
    with pytest.raises(ScenarioError) as info:
        build(data, tmp_path)
    message = str(info.value)
    assert SOURCE in message
    return message


# ---------------------------------------------------------------------------------------------
# A valid file
# ---------------------------------------------------------------------------------------------


def test_valid_file_round_trip(tmp_path: Path) -> None:
    path = tmp_path / "circle.toml"
    path.write_text(VALID_TOML, encoding="utf-8")
    s = load_scenario(path)

    assert s.name == "panda_circle"
    assert s.description.startswith("A circle")
    assert s.duration == 4.0
    assert s.source == str(path)
    assert s.base_dir == tmp_path.resolve()

    r = s.robot
    assert r.urdf is None and r.example_robot == "panda"
    assert r.tip == "panda_hand" and r.task == "xyz" and r.m == 3
    assert r.q0 == (0.0, -0.5, 0.0, -2.0, 0.0, 1.5, 0.8)
    assert r.q_rest is None and r.rest == r.q0
    assert r.locked == {"panda_finger_joint1": 0.01}
    assert r.gravity == (0.0, 0.0, -9.81)
    assert r.singularity == "damp"

    assert s.reference.dim == 3
    point = s.reference.evaluate(0.0)
    assert point.position.tolist() == pytest.approx([0.5, 0.0, 0.5])
    assert point.velocity.tolist() == pytest.approx([0.0, 0.1, 0.0])

    c = s.controller
    assert c.rate_hz == 500.0 and c.period == pytest.approx(0.002)
    assert c.Ks == (20.0, 20.0, 20.0)
    assert c.Kp == (100.0, 100.0, 50.0)
    assert c.K_theta == 5.0 and c.K_theta_for(4) == (5.0,) * 4
    assert c.Kv_for(7) == (1.0,) * 6 + (0.0,)
    assert c.law == "paper"
    with pytest.raises(ScenarioError, match=r"controller\.Kv.*7"):
        c.Kv_for(6, SOURCE)

    f = s.field
    assert (f.enabled, f.gamma, f.eta0, f.eta_min, f.f_max, f.exact_gradient) == (
        True,
        1.0,
        0.3,
        0.02,
        None,
        True,
    )

    ball, post = s.obstacles
    assert ball.name == "ball" and ball.shape == "sphere" and ball.radius == 0.05
    assert ball.length is None and ball.size is None and ball.color == (1.0, 0.0, 0.0)
    assert not ball.position.is_constant
    assert ball.position.evaluate(0.0).position.tolist() == pytest.approx([0.5, 0.0, 0.4])
    assert post.shape == "cylinder" and post.radius == 0.03 and post.length == 0.8
    assert post.position.is_constant and post.color is None

    assert s.external_force is not None and not s.external_force.measured
    assert s.external_force.force.dim == 3

    assert s.sim.dt == 0.0005 and s.sim.log_every == 4 and s.sim.substeps == 4
    assert s.metrics.settle_time == 2.0

    # raw: JSON-serialisable, defaults filled in, and it gives back the same scenario
    text = json.dumps(s.raw)
    again = scenario_from_dict(json.loads(text), base_dir=s.base_dir, source=s.source)
    assert again.raw == s.raw
    assert again.robot == s.robot and again.controller == s.controller
    assert again.field == s.field and again.sim == s.sim
    assert s.raw["robot"]["singularity"] == "damp"
    assert s.raw["sim"] == {"dt": 0.0005, "log_every": 4}
    assert "q_rest" not in s.raw["robot"] and "f_max" not in s.raw["field"]


def test_defaults_and_urdf_relative_to_the_file(tmp_path: Path) -> None:
    (tmp_path / "robots").mkdir()
    (tmp_path / "robots" / "arm.urdf").write_text("<robot name='arm'/>", encoding="utf-8")
    data = base()
    del data["robot"]["example_robot"]
    data["robot"]["urdf"] = "robots/arm.urdf"
    del data["obstacles"]
    s = build(data, tmp_path)
    assert s.robot.urdf == (tmp_path / "robots" / "arm.urdf").resolve()
    assert s.robot.example_robot is None
    assert s.raw["robot"]["urdf"] == "robots/arm.urdf"
    assert s.obstacles == () and s.external_force is None
    assert s.controller.rate_hz == 1000.0 and s.sim.dt == pytest.approx(1e-3)
    assert s.sim.substeps == 1 and s.sim.log_every == 10
    assert s.controller.Kp == (100.0, 100.0)
    assert s.description == ""


def test_with_duration() -> None:
    s = build(base())
    longer = s.with_duration(7.5)
    assert longer.duration == 7.5 and longer.raw["duration"] == 7.5
    assert s.duration == 2.0 and s.raw["duration"] == 2.0
    assert longer.robot == s.robot
    with pytest.raises(ScenarioError, match="duration"):
        s.with_duration(0.0)
    with pytest.raises(ScenarioError, match="duration"):
        s.with_duration(math.inf)


def test_resolve_gain() -> None:
    assert resolve_gain(2.0, 3, "controller.Kv") == (2.0, 2.0, 2.0)
    assert resolve_gain((1.0, 2.0), 2, "controller.Kv") == (1.0, 2.0)
    with pytest.raises(ScenarioError, match=r"f\.toml: controller\.K_theta"):
        resolve_gain((1.0, 2.0), 3, "controller.K_theta", "f.toml")


# ---------------------------------------------------------------------------------------------
# Validation errors name the key path
# ---------------------------------------------------------------------------------------------


def test_unknown_top_key() -> None:
    data = base()
    data["durations"] = 3.0
    message = error_of(data)
    assert "durations" in message and "valid keys" in message and "duration" in message


def test_unknown_key_in_field() -> None:
    data = base()
    data["field"]["gama"] = 1.0
    message = error_of(data)
    assert "field.gama" in message and "[field]" in message
    assert "gamma" in message and "eta_min" in message


def test_unknown_key_in_an_obstacle() -> None:
    data = base()
    data["obstacles"][1]["colour"] = [1, 0, 0]
    message = error_of(data)
    assert "obstacles[1].colour" in message and "color" in message


def test_missing_required_key() -> None:
    data = base()
    del data["robot"]["tip"]
    assert "robot.tip" in error_of(data)


def test_wrong_reference_length() -> None:
    data = base()
    data["reference"]["position"] = [0.4, 0.0, 0.1]
    message = error_of(data)
    assert "reference.position" in message and "expected 2 entries" in message
    assert "found 3" in message


@pytest.mark.parametrize(
    ("key", "value"),
    [("Kp", -1.0), ("Ks", [1.0, 0.0]), ("K_theta", 0), ("Kv", [0.1, -0.1])],
)
def test_negative_or_zero_gain(key: str, value: Any) -> None:
    data = base()
    data["controller"][key] = value
    message = error_of(data)
    assert f"controller.{key}" in message
    assert "found" in message


def test_kv_zero_is_allowed() -> None:
    data = base()
    data["controller"]["Kv"] = 0
    assert build(data).controller.Kv == 0.0


def test_task_gain_of_wrong_length() -> None:
    data = base()
    data["controller"]["Kp"] = [1.0, 2.0, 3.0]
    message = error_of(data)
    assert "controller.Kp" in message and "expected 2 entries" in message


def test_eta_min_not_below_eta0() -> None:
    data = base()
    data["field"]["eta_min"] = 0.3
    message = error_of(data)
    assert "field.eta_min" in message and "eta0" in message and "0.3" in message


def test_both_urdf_and_example_robot(tmp_path: Path) -> None:
    (tmp_path / "arm.urdf").write_text("<robot name='arm'/>", encoding="utf-8")
    data = base()
    data["robot"]["urdf"] = "arm.urdf"
    message = error_of(data, tmp_path)
    assert "robot.urdf" in message and "robot.example_robot" in message and "both" in message


def test_neither_urdf_nor_example_robot() -> None:
    data = base()
    del data["robot"]["example_robot"]
    message = error_of(data)
    assert "robot.urdf" in message and "robot.example_robot" in message and "neither" in message


def test_missing_urdf_file(tmp_path: Path) -> None:
    data = base()
    del data["robot"]["example_robot"]
    data["robot"]["urdf"] = "missing.urdf"
    message = error_of(data, tmp_path)
    assert "robot.urdf" in message and "missing.urdf" in message and "not found" in message


def test_bad_task() -> None:
    data = base()
    data["robot"]["task"] = "xx"
    assert "robot.task" in error_of(data)


def test_bad_name() -> None:
    data = base()
    data["name"] = "../escape"
    assert "name" in error_of(data)


def test_bad_shape() -> None:
    data = base()
    data["obstacles"][0]["shape"] = "cone"
    message = error_of(data)
    assert "obstacles[0].shape" in message and "'cone'" in message
    assert "sphere" in message and "capsule" in message


def test_field_meshes() -> None:
    data = base()
    data["field"]["meshes"] = "hull"
    message = error_of(data)
    assert "field.meshes" in message and "'hull'" in message
    assert "'exact'" in message and "'convex_hull'" in message
    data["field"]["meshes"] = "convex_hull"
    assert build(data).field.meshes == "convex_hull"
    assert build(base()).field.meshes == "exact"


def test_size_key_not_for_the_shape() -> None:
    data = base()
    data["obstacles"][0]["length"] = 0.5
    message = error_of(data)
    assert "obstacles[0].length" in message and "sphere" in message and "radius" in message


def test_missing_size_key() -> None:
    data = base()
    data["obstacles"][1] = {"name": "c", "shape": "capsule", "radius": 0.1, "position": [0, 0, 0]}
    assert "obstacles[1].length" in error_of(data)


def test_duplicate_obstacle_names() -> None:
    data = base()
    data["obstacles"][1]["name"] = "a"
    message = error_of(data)
    assert "obstacles[1].name" in message and "'a'" in message and "obstacles[0]" in message


def test_color_out_of_range() -> None:
    data = base()
    data["obstacles"][0]["color"] = [0.5, 1.5, 0.0]
    assert "obstacles[0].color[1]" in error_of(data)


def test_dt_not_dividing_the_control_period() -> None:
    data = base()
    data["sim"] = {"dt": 0.0003}
    message = error_of(data)
    assert "sim.dt" in message and "0.0003" in message and "rate_hz" in message


def test_dt_larger_than_the_control_period() -> None:
    data = base()
    data["controller"]["rate_hz"] = 1000
    data["sim"] = {"dt": 0.002}
    assert "sim.dt" in error_of(data)


def test_toml_syntax_error_names_the_line(tmp_path: Path) -> None:
    path = tmp_path / "broken.toml"
    path.write_text('name = "x"\nduration = 1.0\n[robot\ntip = "a"\n', encoding="utf-8")
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    message = str(info.value)
    assert str(path) in message and "line 3" in message


def test_missing_scenario_file(tmp_path: Path) -> None:
    with pytest.raises(ScenarioError, match="not found"):
        load_scenario(tmp_path / "nope.toml")


def test_unsafe_expression_names_its_path() -> None:
    data = base()
    data["obstacles"][0]["position"] = [0.5, "__import__('os')", 0.0]
    with pytest.raises(ExpressionError) as info:
        build(data)
    message = str(info.value)
    assert "obstacles[0].position[1]" in message and SOURCE in message


def test_expression_with_an_unknown_name() -> None:
    data = base()
    data["reference"]["position"] = [0.4, "0.1*sin(x)"]
    with pytest.raises(ExpressionError) as info:
        build(data)
    message = str(info.value)
    assert "reference.position[1]" in message and "'x'" in message


def test_expression_undefined_at_the_start() -> None:
    data = base()
    data["external_force"] = {"force": [0, 0, "1/t"]}
    with pytest.raises(ExpressionError, match=r"external_force\.force\[2\]"):
        build(data)


# ---------------------------------------------------------------------------------------------
# Overrides
# ---------------------------------------------------------------------------------------------


def test_override_sets_values() -> None:
    data = base()
    out = apply_overrides(data, ["field.gamma=0", "robot.q0=[0, 1, 0, 0]", "duration = 3.5"])
    assert out["field"]["gamma"] == 0
    assert out["robot"]["q0"] == [0, 1, 0, 0]
    assert out["duration"] == 3.5
    assert data == base()  # the input is left alone
    s = build(out)
    assert s.field.gamma == 0.0 and s.robot.q0 == (0.0, 1.0, 0.0, 0.0)


def test_override_list_index() -> None:
    out = apply_overrides(base(), ["obstacles.0.radius=0.3", "robot.q0.2=0.7"])
    assert out["obstacles"][0]["radius"] == 0.3
    assert out["robot"]["q0"] == [0.0, 0.0, 0.7, 0.0]
    assert build(out).obstacles[0].radius == 0.3


def test_override_of_an_absent_optional_key() -> None:
    out = apply_overrides(base(), ["field.f_max=50", "sim.log_every=2", "robot.locked.j1=0.5"])
    s = build(out)
    assert s.field.f_max == 50.0 and s.sim.log_every == 2 and s.robot.locked == {"j1": 0.5}


def test_override_string_values() -> None:
    out = apply_overrides(
        base(),
        [
            'reference.position=["3.2", "1.8 + 0.1*sin(t)"]',
            "robot.tip=panda_link8",
            "description=two words",
            'name="quoted"',
        ],
    )
    assert out["reference"]["position"] == ["3.2", "1.8 + 0.1*sin(t)"]
    assert out["robot"]["tip"] == "panda_link8"
    assert out["description"] == "two words"
    assert out["name"] == "quoted"
    s = build(out)
    assert s.reference.evaluate(0.0).position.tolist() == pytest.approx([3.2, 1.8])


@pytest.mark.parametrize(
    ("override", "expected"),
    [
        ("field.gama=0", ["field.gama", "valid keys", "gamma", "eta0"]),
        ("durationn=1", ["durationn", "valid keys", "duration", "robot"]),
        ("obstacles.0.mass=1", ["obstacles.0.mass", "radius", "shape"]),
        ("obstacles.5.radius=1", ["index 5", "0 to 1"]),
        ("obstacles.first.radius=1", ["integer index", "'first'"]),
        ("robot.tip.x=1", ["robot.tip", "value"]),
    ],
)
def test_override_unknown_key(override: str, expected: list[str]) -> None:
    with pytest.raises(ScenarioError) as info:
        apply_overrides(base(), [override], source=SOURCE)
    message = str(info.value)
    assert override in message and SOURCE in message
    for text in expected:
        assert text in message


def test_override_without_equals() -> None:
    with pytest.raises(ScenarioError, match="'='"):
        apply_overrides(base(), ["field.gamma"])


def test_override_value_is_validated(tmp_path: Path) -> None:
    path = tmp_path / "s.toml"
    path.write_text(VALID_TOML, encoding="utf-8")
    with pytest.raises(ScenarioError) as info:
        load_scenario(path, ["field.eta0=-1"])
    assert "field.eta0" in str(info.value) and str(path) in str(info.value)
    s = load_scenario(path, ["field.enabled=false", "obstacles.1.length=1.2"])
    assert not s.field.enabled and s.obstacles[1].length == 1.2
    assert s.raw["field"]["enabled"] is False


def test_scenario_is_frozen() -> None:
    s = build(copy.deepcopy(base()))
    with pytest.raises(AttributeError):
        s.duration = 1.0  # type: ignore[misc]
