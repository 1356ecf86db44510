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
    assert s.raw["sim"] == {
        "dt": 0.0005,
        "log_every": 4,
        "joint_dynamics": "none",
        "plant": "pinocchio",
    }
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


# ---------------------------------------------------------------------------------------------
# Bounds: refused at load, one line naming the file and the key
# ---------------------------------------------------------------------------------------------


def one_line_error(data: dict[str, Any], *keys: str) -> str:
    """The error of ``data``: one line, no raw control character, naming the file and ``keys``."""
    message = error_of(data)
    assert "\n" not in message and "\x1b" not in message and "\x07" not in message
    for key in keys:
        assert key in message, (key, message)
    return message


def test_limits_are_documented_constants() -> None:
    import vffnull.scenario as scenario

    assert scenario.MAX_TICKS == 10_000_000
    assert (scenario.MIN_RATE_HZ, scenario.MAX_RATE_HZ) == (1.0, 100_000.0)
    assert scenario.MIN_DT == 1e-6 and scenario.MAX_SUBSTEPS == 1000
    assert scenario.MAX_NAME_LENGTH == 64
    doc = scenario.__doc__ or ""
    for name in ("MAX_TICKS", "MIN_RATE_HZ", "MAX_RATE_HZ", "MIN_DT", "MAX_SUBSTEPS"):
        assert name in doc


def test_control_ticks_at_most_1e7() -> None:
    data = base()
    data["duration"] = 10_000.0  # 10^7 ticks at 1 kHz: the limit itself is allowed
    assert build(data).duration == 10_000.0
    data["duration"] = 10_001.0
    message = one_line_error(data, "duration", "10,001,000 control ticks", "10,000,000")
    assert "controller.rate_hz = 1000 Hz" in message
    for duration in (2e4, 1e5, 1e308):
        data["duration"] = duration
        one_line_error(data, "duration", "control ticks")
    data["duration"] = 200.0
    data["controller"]["rate_hz"] = 100_000
    assert "20,000,000 control ticks" in one_line_error(data, "duration")


@pytest.mark.parametrize(("rate", "ok"), [(1, True), (1e5, True), (0.5, False), (1e6, False)])
def test_rate_between_1_hz_and_100_khz(rate: float, ok: bool) -> None:
    data = base()
    data["controller"]["rate_hz"] = rate
    if ok:
        assert build(data).controller.rate_hz == rate
    else:
        one_line_error(data, "controller.rate_hz", ">= 1 and <= 100000")


@pytest.mark.parametrize("dt", [1e-9, 1e-7, 9.9e-7])
def test_dt_at_least_1_us(dt: float) -> None:
    data = base()
    data["sim"] = {"dt": dt}
    one_line_error(data, "sim.dt", ">= 1e-06")


def test_substeps_at_most_1000() -> None:
    data = base()
    data["controller"]["rate_hz"] = 1
    data["sim"] = {"dt": 1e-3}
    assert build(data).sim.substeps == 1000
    data["sim"] = {"dt": 1e-4}
    one_line_error(data, "sim.dt", "10000 plant steps", "limit of 1000", "sim.dt >= 0.001")
    data["controller"]["rate_hz"] = 1000
    data["sim"] = {"dt": 1e-6}
    assert build(data).sim.substeps == 1000


HUGE = 10**400


@pytest.mark.parametrize(
    ("path", "key"),
    [
        (("duration",), "duration"),
        (("controller", "rate_hz"), "controller.rate_hz"),
        (("controller", "Ks"), "controller.Ks"),
        (("field", "gamma"), "field.gamma"),
        (("field", "f_max"), "field.f_max"),
        (("metrics", "settle_time"), "metrics.settle_time"),
        (("sim", "log_every"), "sim.log_every"),
        (("sim", "dt"), "sim.dt"),
    ],
)
def test_huge_integers_are_refused(path: tuple[str, ...], key: str) -> None:
    data = base()
    table = data
    for part in path[:-1]:
        table = table.setdefault(part, {})
    table[path[-1]] = HUGE
    message = one_line_error(data, key, "integer of about 401 digits")
    assert len(message) < 300


@pytest.mark.parametrize(
    ("where", "key"),
    [
        (lambda d: d["robot"]["q0"], "robot.q0[1]"),
        (
            lambda d: d["controller"].__setitem__("Kp", [1.0, 1.0]) or d["controller"]["Kp"],
            "controller.Kp[1]",
        ),
        (lambda d: d["obstacles"][1]["size"], "obstacles[1].size[1]"),
        (lambda d: d["reference"]["position"], "reference.position[1]"),
    ],
)
def test_huge_integers_in_arrays_are_refused(where: Any, key: str) -> None:
    data = base()
    where(data)[1] = HUGE
    one_line_error(data, key, "finite")
    data["obstacles"][0]["radius"] = HUGE
    one_line_error(data, "finite")


def test_huge_integers_in_a_file_and_in_an_override(tmp_path: Path) -> None:
    path = tmp_path / "s.toml"
    path.write_text(VALID_TOML.replace("duration = 4.0", "duration = " + "9" * 5000), "utf-8")
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    message = str(info.value)
    assert str(path) in message and "integer too long" in message and len(message) < 300
    path.write_text(VALID_TOML, encoding="utf-8")
    for value in ("9" * 400, "9" * 5000, "[" + "9" * 5000 + "]"):
        with pytest.raises(ScenarioError) as info:
            load_scenario(path, [f"duration={value}"])
        assert str(path) in str(info.value) and len(str(info.value)) < 400
    with pytest.raises(ScenarioError, match="out of range"):
        load_scenario(path, ["obstacles." + "9" * 5000 + ".radius=1"])


@pytest.mark.parametrize("depth", [20, 600, 5000])
def test_deep_nesting_in_a_file(tmp_path: Path, depth: int) -> None:
    path = tmp_path / "deep.toml"
    for value in ("[" * depth + "]" * depth, "{a = " * depth + "1" + "}" * depth):
        path.write_text(VALID_TOML.replace("q0 = [", f"q_deep = {value}\nq0 = ["), "utf-8")
        with pytest.raises(ScenarioError) as info:
            load_scenario(path)
        message = str(info.value)
        assert str(path) in message and "nested" in message and "\n" not in message
        if depth == 20:  # readable: the key path of the too deep value is named
            assert "robot.q_deep" in message


def test_deep_nesting_in_an_override_and_a_dict(tmp_path: Path) -> None:
    path = tmp_path / "s.toml"
    path.write_text(VALID_TOML, encoding="utf-8")
    for depth in (20, 5000):
        with pytest.raises(ScenarioError, match="nested"):
            load_scenario(path, ["robot.q0=" + "[" * depth + "]" * depth])
    data = base()
    deep: list[Any] = []
    data["robot"]["q0"] = deep
    for _ in range(3000):
        deep.append([])
        deep = deep[0]
    one_line_error(data, "robot.q0", "nested more than 16 deep")


def test_files_that_are_too_large_or_not_files(tmp_path: Path) -> None:
    path = tmp_path / "big.toml"
    path.write_text(VALID_TOML + "#" * 1_000_000 + "\n", encoding="utf-8")
    with pytest.raises(ScenarioError, match="larger than the limit of 1,000,000 bytes"):
        load_scenario(path)
    with pytest.raises(ScenarioError, match="not a regular file"):
        load_scenario(tmp_path)
    with pytest.raises(ScenarioError, match="not a regular file"):
        load_scenario("/dev/zero")


@pytest.mark.parametrize(
    ("change", "key"),
    [
        (lambda d: d.__setitem__("duration", math.nan), "duration"),
        (lambda d: d["controller"].__setitem__("Kp", math.inf), "controller.Kp"),
        (lambda d: d["robot"].__setitem__("gravity", [0, 0, math.nan]), "robot.gravity[2]"),
        (lambda d: d["obstacles"][0].__setitem__("color", [0, math.inf, 0]), "color[1]"),
        (lambda d: d["field"].__setitem__("f_max", math.inf), "field.f_max"),
        (lambda d: d["reference"].__setitem__("position", [math.nan, 0.0]), "position[0]"),
        (lambda d: d["obstacles"][0].__setitem__("radius", math.inf), "obstacles[0].radius"),
    ],
)
def test_nan_and_inf_are_refused(change: Any, key: str) -> None:
    data = base()
    change(data)
    one_line_error(data, key, "finite")


# ---------------------------------------------------------------------------------------------
# Names
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("name", "why"),
    [
        ("", "empty"),
        ("  ", "empty"),
        ("a/b", "'/'"),
        ("..\\x", "'\\\\'"),
        ("ball\x1b]0;pwned\x07", "U+001B"),
        ("\x1b[2J", "U+001B"),
        ("tab\there", "U+0009"),
        ("rtl\u202etxt", "U+202E"),
        ("x" * 65, "65 characters"),
        (3, "a string"),
    ],
)
def test_obstacle_names_are_validated(name: Any, why: str) -> None:
    data = base()
    data["obstacles"][1]["name"] = name
    message = one_line_error(data, "obstacles[1].name", why)
    assert "1 to 64 characters" in message and "'/'" in message and "control characters" in message


def test_obstacle_names_that_are_fine() -> None:
    data = base()
    data["obstacles"][0]["name"] = "x" * 64
    data["obstacles"][1]["name"] = "Hindernis 2 (grün) <b>&"
    s = build(data)
    assert [o.name for o in s.obstacles] == ["x" * 64, "Hindernis 2 (grün) <b>&"]


@pytest.mark.parametrize("name", ["a" * 65, "a/b", "a\\b", "x\x1by", "", ".hidden"])
def test_scenario_names_are_safe_folder_names(name: str) -> None:
    data = base()
    data["name"] = name
    one_line_error(data, "name", "1 to 64 letters")
    data["name"] = "a" * 64
    assert build(data).name == "a" * 64


def test_control_characters_in_keys_are_escaped_in_messages() -> None:
    data = base()
    data["field"]["\x1b]0;pwned\x07"] = 1.0
    message = one_line_error(data, "field.\\x1b]0;pwned\\x07")
    assert "valid keys" in message
    with pytest.raises(ScenarioError) as info:
        apply_overrides(base(), ["field.\x1b[2J=1"], source=SOURCE)
    assert "\x1b" not in str(info.value) and "\\x1b[2J" in str(info.value)


# ---------------------------------------------------------------------------------------------
# Expressions: checked over the whole run, and named when they fail during it
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("table", "value", "key", "t", "why"),
    [
        ("obstacle", [0.5, "1/(t - 0.1)", 0.0], "obstacles[0].position[1]", 0.1, "division"),
        ("obstacle", [0.5, "log(abs(t - 1.5))", 0.0], "obstacles[0].position[1]", 1.5, "log"),
        ("obstacle", [0.5, "sqrt(1 - t)", 0], "obstacles[0].position[1]", 1001 * 0.001, "sqrt"),
        ("reference", [0.4, "sqrt(abs(1 - t))"], "reference.position[1]", 1.0, "unbounded"),
        ("force", [0, 0, "1/(t - 0.5)"], "external_force.force[2]", 0.5, "division"),
    ],
)
def test_expressions_failing_during_the_run_are_refused_at_load(
    table: str, value: list[Any], key: str, t: float, why: str
) -> None:
    data = base()
    if table == "obstacle":
        data["obstacles"][0]["position"] = value
    elif table == "reference":
        data["reference"]["position"] = value
    else:
        data["external_force"] = {"force": value}
    with pytest.raises(ExpressionError) as info:
        build(data)
    message = str(info.value)
    assert message.startswith(f"{SOURCE}: ") and key in message and why in message
    assert f"t = {round(t, 9)!r} s" in message  # (to the nanosecond: no float noise)
    assert info.value.t == t and info.value.field.endswith(key)  # type: ignore[attr-defined]


def test_expressions_of_a_long_run_are_sampled_on_round_ticks() -> None:
    data = base()
    data["duration"] = 1000.0  # 10^6 ticks: every 500th (0.5 s) is checked
    data["obstacles"][0]["position"] = [0.5, "1/(t - 137.5)", 0.0]
    with pytest.raises(ExpressionError, match=r"t = 137\.5 s: division by zero"):
        build(data)
    data["obstacles"][0]["position"] = [0.5, "1/(t - 137.501)", 0.0]  # between the samples
    build(data)


def test_an_expression_failing_between_the_samples_names_file_key_and_time() -> None:
    data = base()
    data["duration"] = 10.0  # 10,001 ticks: every 5th is checked at load
    data["obstacles"][0]["position"] = [0.5, "1/(t - 0.101)", 0.0]
    s = build(data)
    t = 101 * s.controller.period  # the simulator's tick time
    trajectory = s.obstacles[0].position
    assert trajectory.source == SOURCE and trajectory.paths[1] == "obstacles[0].position[1]"
    with pytest.raises(ExpressionError) as info:
        trajectory.position_at(t)
    assert str(info.value) == (
        f"{SOURCE}: obstacles[0].position[1]: expression '1/(t - 0.101)' cannot be evaluated "
        "at t = 0.101 s: division by zero"
    )
    with pytest.raises(ExpressionError, match=r"obstacles\[0\]\.position\[1\]"):
        trajectory.evaluate(t)


def test_with_duration_checks_the_new_run() -> None:
    data = base()
    data["obstacles"][0]["position"] = [0.5, "1/(t - 3)", 0.0]
    s = build(data)
    with pytest.raises(ExpressionError, match=r"obstacles\[0\]\.position\[1\].*t = 3\.0 s"):
        s.with_duration(7.5)
    with pytest.raises(ScenarioError, match="control ticks"):
        s.with_duration(1e5)
    with pytest.raises(ScenarioError, match=r"scenario\.toml: duration: expected a finite"):
        s.with_duration(10**400)
    assert s.with_duration(2.9).raw["duration"] == 2.9


def test_a_bad_override_value_is_blamed_on_the_override() -> None:
    """A value given on the command line (or a sweep's grid) that fails validation names the
    override, not only the file, whose own value is fine; the file's own mistakes keep their
    message."""
    case1 = Path(__file__).resolve().parent.parent / "scenarios" / "paper_case1.toml"
    cases = [
        (["field.gamma=abc"], "override 'field.gamma=abc': field.gamma: expected a finite number"),
        (["obstacles.0.radius=-1"], "override 'obstacles.0.radius=-1': obstacles[0].radius:"),
        (
            ["controller.Kp={rate=1e10}"],
            "override 'controller.Kp={rate=1e10}': controller.Kp.rate:",
        ),
        # the last override of a key is the one used, and blamed
        (["duration=1", "duration=-1"], "override 'duration=-1': duration: expected"),
    ]
    for overrides, message in cases:
        with pytest.raises(ScenarioError) as info:
            load_scenario(case1, overrides)
        assert str(info.value).startswith(f"{case1}: override "), str(info.value)
        assert message in str(info.value), str(info.value)
    # an override of another key leaves a mistake elsewhere to its own message
    with pytest.raises(ScenarioError) as info:
        load_scenario(case1, ["field.gamma=0.1", "obstacles.0.radius=0"])
    assert "override 'obstacles.0.radius=0'" in str(info.value)
    assert "field.gamma" not in str(info.value)


def test_paths_forces_and_f_max_beyond_their_range_are_refused_at_load() -> None:
    """A path leaving ±1e6 m during the run (a moving obstacle, the reference), a constant
    reference or external force beyond it, and an f_max beyond 1e9 N are refused before the
    run (they ended it 'failed' or 'diverged' after the first tick, with overflows)."""
    case1 = Path(__file__).resolve().parent.parent / "scenarios" / "paper_case1.toml"
    cases = [
        (
            ['obstacles.0.position=[1.8, "2.1 + 1e7*t", 0.0]'],
            r"obstacles\[0\]\.position\[1\]: "
            r"expression '2\.1 \+ 1e7\*t' cannot be evaluated at t = 0\.1 s: its value 1000002 is "
            r"beyond ±1e\+06",
        ),
        (
            ["reference.position=[3.2, 1e300]"],
            r"reference\.position\[1\]: .* at t = 0\.0 s: its "
            r"value 1e\+300 is beyond ±1e\+06",
        ),
        (
            ['reference.position=[3.2, "1e300*t"]'],
            r"reference\.position\[1\]: .* at t = 0\.0\d+ s: its",
        ),
        (["external_force.force=[0, 1e300, 0]"], r"external_force\.force\[1\]: .* beyond"),
        (["field.f_max=1e200"], r"field\.f_max: expected a finite number > 0 and <= 1e\+09 \[N\]"),
    ]
    for overrides, match in cases:
        with pytest.raises(ScenarioError, match=match):
            load_scenario(case1, overrides)
    # a moving path's constant coordinates too
    for partly in (
        'reference.position=[1e300, "1.8 + 0.1*t"]',
        'external_force.force=[1e300, "0*t", 0]',
        'obstacles.0.position=[1e300, "2.1 - sin(t - 1)", 0.0]',
    ):
        with pytest.raises(ScenarioError, match=r"\[0\]: expression '1e\+300' .* beyond ±1e\+06"):
            load_scenario(case1, [partly])
    # within the range: loads
    load_scenario(case1, ['obstacles.0.position=[1.8, "2.1 + 9e4*t", 0.0]', "field.f_max=1e9"])


def test_a_mistake_of_the_file_keeps_its_message_beside_an_override(tmp_path: Path) -> None:
    """An override of another key does not take the blame for the file's own mistake."""
    path = tmp_path / "s.toml"
    path.write_text(VALID_TOML.replace("eta0 = ", "eta0 = -1 # ", 1), encoding="utf-8")
    with pytest.raises(ScenarioError) as info:
        load_scenario(path, ["field.gamma=0.1"])
    assert str(info.value).startswith(f"{path}: field.eta0:"), str(info.value)
    assert "override" not in str(info.value)
