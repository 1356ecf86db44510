"""Tests of the obstacle shape registry and of its three readers: the scenario schema, the
obstacles' coal geometry (which the field uses) and the viewer's three.js geometry."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import coal
import numpy as np
import pytest

from vffnull.errors import ScenarioError, StateError
from vffnull.obstacles import shapes
from vffnull.obstacles.obstacle import Obstacle
from vffnull.obstacles.shapes import SHAPE_SIZES, SHAPES, SIZE_KEYS, Shape, shape_names
from vffnull.obstacles.trajectory import Trajectory
from vffnull.scenario import load_scenario, scenario_from_dict
from vffnull.viz.viewer import ObstacleShape, ObstacleTrack, ViewerStyle
from vffnull.viz.viewer.geometry import _Ids
from vffnull.viz.viewer.objects import _obstacle_object

CASE1 = Path(__file__).resolve().parents[1] / "scenarios" / "paper_case1.toml"
ORIGIN = Trajectory.constant([0.0, 0.0, 0.0])

#: One valid set of sizes per shape, with its coal type and its expected half extent [m].
CASES: dict[str, tuple[dict[str, Any], type, tuple[float, float, float]]] = {
    "sphere": ({"radius": 0.2}, coal.Sphere, (0.2, 0.2, 0.2)),
    "cylinder": ({"radius": 0.2, "length": 0.5}, coal.Cylinder, (0.2, 0.2, 0.25)),
    "box": ({"size": (0.1, 0.2, 0.4)}, coal.Box, (0.05, 0.1, 0.2)),
    "capsule": ({"radius": 0.1, "length": 0.4}, coal.Capsule, (0.1, 0.1, 0.3)),
}


def coal_distance(a: coal.ShapeBase, b: coal.ShapeBase, offset: list[float]) -> float:
    """The distance [m] between ``a`` at the origin and ``b`` translated by ``offset``."""
    tb = coal.Transform3s()
    tb.setTranslation(np.array(offset, dtype=float))
    return float(
        coal.distance(a, coal.Transform3s(), b, tb, coal.DistanceRequest(), coal.DistanceResult())
    )


def three_geometry(shape: ObstacleShape) -> dict[str, Any]:
    """The three.js geometry of an obstacle as the viewer makes it."""
    obj = _obstacle_object(_Ids(), ViewerStyle(), shape)
    assert len(obj["geometries"]) == 1
    return obj["geometries"][0]


# ------------------------------------------------------------------------------ the registry


def test_registry_lists_the_four_shapes_and_their_sizes() -> None:
    assert shape_names() == ("sphere", "cylinder", "box", "capsule")
    assert dict(SHAPE_SIZES) == {
        "sphere": ("radius",),
        "cylinder": ("radius", "length"),
        "box": ("size",),
        "capsule": ("radius", "length"),
    }
    assert list(SIZE_KEYS) == ["radius", "length", "size"]
    assert SIZE_KEYS["radius"].rule == "radius > 0 and <= 1e+06 [m]"
    assert SIZE_KEYS["size"].rule == "size = 3 values > 0 and <= 1e+06 [m] (x, y, z)"
    assert SHAPES["capsule"].takes == "'radius' and 'length'"
    with pytest.raises(TypeError):
        SHAPES["cone"] = SHAPES["sphere"]  # type: ignore[index]


@pytest.mark.parametrize("name", list(CASES))
def test_each_shape_gives_its_coal_and_viewer_geometry(name: str) -> None:
    values, coal_type, half = CASES[name]
    entry = SHAPES[name]
    sizes = entry.sizes_of(values)
    geometry = entry.coal_geometry(sizes)
    assert isinstance(geometry, coal_type)
    assert entry.half_extent(sizes) == pytest.approx(half, abs=1e-15)
    # the coal shape and the viewer's extent agree: a unit sphere just outside the extent
    # along z is 1 m from the shape's top minus the unit radius
    top = half[2]
    assert coal_distance(geometry, coal.Sphere(0.5), [0.0, 0.0, top + 1.5]) == pytest.approx(
        1.0, abs=1e-9
    )
    obstacle = Obstacle("o", name, ORIGIN, **values)
    assert obstacle.sizes() == sizes
    assert isinstance(obstacle.geometry(), coal_type)


@pytest.mark.parametrize(
    ("values", "expected"),
    [
        ({"radius": 0.0}, "radius > 0"),
        ({"radius": -1.0}, "radius > 0"),
        ({"radius": math.nan}, "radius > 0"),
        ({"radius": math.inf}, "radius > 0"),
        ({"radius": True}, "radius > 0"),
        ({"radius": 10**400}, "radius > 0"),
        ({"radius": 1e300}, "radius > 0 and <= 1e+06 [m], got 1e+300"),  # (coal fails there)
        ({"radius": 1e6}, None),
        ({}, "radius > 0 and <= 1e+06 [m], got None"),
        ({"radius": 0.1, "length": 0.2}, "'length' is not a size of a sphere"),
    ],
)
def test_sphere_sizes_are_checked(values: dict[str, Any], expected: str | None) -> None:
    if expected is None:
        assert SHAPES["sphere"].size_problem(values) is None
        return
    assert expected in (SHAPES["sphere"].size_problem(values) or "")
    with pytest.raises(ScenarioError, match=r"obstacle 'o'") as info:
        Obstacle("o", "sphere", ORIGIN, **values)
    assert expected in str(info.value)


def test_box_size_needs_three_positive_lengths() -> None:
    for size in [(0.1, 0.2), (0.1, 0.0, 0.3), (0.1, 0.2, 0.3, 0.4), 0.1]:
        with pytest.raises(ScenarioError, match=r"size = 3 values > 0 and <= 1e\+06 \[m\]"):
            Obstacle("b", "box", ORIGIN, size=size)  # type: ignore[arg-type]
    assert Obstacle("b", "box", ORIGIN, size=(1, 2, 3)).sizes() == {"size": (1.0, 2.0, 3.0)}


def test_unknown_shape_lists_the_registry() -> None:
    with pytest.raises(ScenarioError, match="valid shapes: sphere, cylinder, box, capsule"):
        Obstacle("x", "cone", ORIGIN, radius=0.1)


@pytest.mark.parametrize(
    ("name", "why"),
    [
        ("", "empty"),
        ("   ", "empty"),
        ("a/b", "'/'"),
        ("a\\b", "'\\\\'"),
        ("ball\x1b]0;title\x07", "U+001B"),
        ("ball\u202e", "U+202E"),
        ("x" * 65, "65 characters"),
    ],
)
def test_obstacle_names_are_checked(name: str, why: str) -> None:
    with pytest.raises(ScenarioError, match="invalid name") as info:
        Obstacle(name, "sphere", ORIGIN, radius=0.1)
    message = str(info.value)
    assert why in message and "\x1b" not in message
    assert Obstacle("x" * 64, "sphere", ORIGIN, radius=0.1).name == "x" * 64
    assert Obstacle("Kugel 1 (grün)", "sphere", ORIGIN, radius=0.1).name == "Kugel 1 (grün)"


def test_a_shape_entry_is_checked() -> None:
    def make(name: str, sizes: tuple[Any, ...]) -> Shape:
        return Shape(name, sizes, make_coal=lambda s: coal.Sphere(1.0), make_viewer=lambda s: {})

    radius = SIZE_KEYS["radius"]
    with pytest.raises(ScenarioError, match="shape name"):
        make("", (radius,))
    with pytest.raises(ScenarioError, match="distinct size keys among radius, length, size"):
        make("twice", (radius, radius))
    with pytest.raises(ScenarioError, match="distinct size keys"):
        make("other", (shapes.SizeKey("height", "the height"),))
    with pytest.raises(ScenarioError, match="distinct size keys"):
        make("none", ())
    with pytest.raises(ScenarioError, match="unknown viewer geometry kind 'torus'"):
        shapes.half_extent_of({"kind": "torus"})


# ------------------------------------------------------------------------------ the viewer


def test_viewer_geometry_of_the_four_shapes() -> None:
    sphere = three_geometry(ObstacleShape("s", "sphere", 0.2, None, None))
    assert sphere["type"] == "SphereGeometry" and sphere["radius"] == 0.2
    box = three_geometry(ObstacleShape("b", "box", None, None, (0.1, 0.2, 0.4)))
    assert (box["type"], box["width"], box["height"], box["depth"]) == (
        "BoxGeometry",
        0.1,
        0.2,
        0.4,
    )
    cyl = three_geometry(ObstacleShape("c", "cylinder", 0.2, 0.5, None))
    assert cyl["type"] == "CylinderGeometry"
    assert (cyl["radiusTop"], cyl["radiusBottom"], cyl["height"]) == (0.2, 0.2, 0.5)
    cap = three_geometry(ObstacleShape("p", "capsule", 0.1, 0.4, None))
    assert cap["type"] == "BufferGeometry"
    np.testing.assert_allclose(
        ObstacleShape("p", "capsule", 0.1, 0.4, None).half_extent(), [0.1, 0.1, 0.3]
    )


def test_viewer_refuses_a_kind_it_cannot_draw(monkeypatch: pytest.MonkeyPatch) -> None:
    blob = Shape(
        "blob",
        (SIZE_KEYS["radius"],),
        make_coal=lambda s: coal.Sphere(float(s["radius"])),  # type: ignore[arg-type]
        make_viewer=lambda s: {"kind": "metaball", "radius": s["radius"]},
    )
    monkeypatch.setitem(shapes._REGISTRY, "blob", blob)
    with pytest.raises(StateError, match="cannot draw the geometry kind 'metaball'"):
        three_geometry(ObstacleShape("b", "blob", 0.1, None, None))  # type: ignore[arg-type]


# ------------------------------------------------------------------------------ a fifth shape

#: A cone: one registry entry, nothing else. Its apex is at +length/2 on z, like coal's Cone.
CONE = Shape(
    "cone",
    (SIZE_KEYS["radius"], SIZE_KEYS["length"]),
    make_coal=lambda s: coal.Cone(float(s["radius"]), float(s["length"])),  # type: ignore[arg-type]
    make_viewer=lambda s: {
        "kind": "cylinder",
        "radius_top": 0.0,
        "radius_bottom": s["radius"],
        "height": s["length"],
    },
    description="a cone with its apex up (+z)",
)


@pytest.fixture
def with_cone(monkeypatch: pytest.MonkeyPatch) -> None:
    """The registry with a cone added (for this test only)."""
    monkeypatch.setitem(shapes._REGISTRY, "cone", CONE)


def cone_scenario(**changes: Any) -> dict[str, Any]:
    obstacle = {"name": "cone", "shape": "cone", "radius": 0.2, "length": 0.6}
    obstacle.update(changes)
    obstacle["position"] = [1.8, "2.1 - sin(t - 1)", 0.0]
    return obstacle


@pytest.mark.usefixtures("with_cone")
def test_a_registered_shape_reaches_the_scenario_the_field_and_the_viewer() -> None:
    # the scenario schema: the shape name and its size keys come from the registry
    s = load_scenario(
        CASE1,
        ["obstacles.0.shape=cone", "obstacles.0.length=0.6", "duration=0.01"],
    )
    spec = s.obstacles[0]
    assert (spec.shape, spec.radius, spec.length, spec.size) == ("cone", 0.2, 0.6, None)
    assert dict(SHAPE_SIZES)["cone"] == ("radius", "length")

    # coal: the obstacle's geometry is the registry's; apex at +0.3 m, a 0.1 m ball 1.4 m above
    obstacle = Obstacle(spec.name, spec.shape, spec.position, radius=spec.radius, length=0.6)
    geometry = obstacle.geometry()
    assert isinstance(geometry, coal.Cone)
    assert coal_distance(geometry, coal.Sphere(0.1), [0.0, 0.0, 1.7]) == pytest.approx(1.3)
    assert coal_distance(geometry, coal.Sphere(0.1), [0.0, 0.0, -1.3]) == pytest.approx(0.9)

    # the field, through the public loop API: the run's field measures the cone
    import vffnull

    run = vffnull.build_run(s)
    assert run.obstacles[0].shape == "cone"
    q = np.array(s.robot.q0)
    ref = s.reference.evaluate(0.0)
    positions = np.array([o.position(0.0) for o in run.obstacles])
    step = run.controller.step(q, np.zeros_like(q), *ref, positions)
    assert np.all(np.isfinite(step.tau))

    # the viewer: a cylinder geometry with a zero top radius, turned so that its axis is z
    shape = ObstacleShape("cone", "cone", 0.2, 0.6, None)  # type: ignore[arg-type]
    geom = three_geometry(shape)
    assert geom["type"] == "CylinderGeometry"
    assert (geom["radiusTop"], geom["radiusBottom"], geom["height"]) == (0.0, 0.2, 0.6)
    np.testing.assert_allclose(shape.half_extent(), [0.2, 0.2, 0.3])
    track = ObstacleTrack("cone", "cone", 0.2, 0.6, None, np.zeros((3, 3)))  # type: ignore[arg-type]
    assert track.half_extent()[2] == pytest.approx(0.3)


@pytest.mark.usefixtures("with_cone")
def test_a_registered_shape_gets_the_schema_messages() -> None:
    data = _base_with(cone_scenario(length=None))
    with pytest.raises(ScenarioError) as info:
        scenario_from_dict(data, base_dir=CASE1.parent, source="s.toml")
    message = str(info.value)
    assert "obstacles[0].length" in message and "a cone takes 'radius' and 'length'" in message
    data = _base_with(cone_scenario(size=[1, 1, 1]))
    with pytest.raises(ScenarioError, match=r"obstacles\[0\]\.size.*not a size of a cone"):
        scenario_from_dict(data, base_dir=CASE1.parent, source="s.toml")
    data = _base_with(cone_scenario(shape="pyramid"))
    with pytest.raises(ScenarioError, match=r"obstacles\[0\]\.shape.*'capsule', 'cone'"):
        scenario_from_dict(data, base_dir=CASE1.parent, source="s.toml")


def test_without_the_entry_a_cone_is_refused() -> None:
    with pytest.raises(ScenarioError, match=r"obstacles\[0\]\.shape.*'cone'"):
        scenario_from_dict(_base_with(cone_scenario()), base_dir=CASE1.parent, source="s.toml")
    with pytest.raises(StateError, match="unknown shape"):
        ObstacleShape("c", "cone", 0.2, 0.6, None)  # type: ignore[arg-type]


def _base_with(obstacle: dict[str, Any]) -> dict[str, Any]:
    """A valid planar scenario with one obstacle (None values left out)."""
    return {
        "name": "shapes",
        "duration": 1.0,
        "robot": {"urdf": "../robots/planar_4dof.urdf", "tip": "ee", "task": "xy", "q0": [0.0] * 4},
        "reference": {"position": [3.2, 1.8]},
        "controller": {"Ks": 8.0, "Kp": 30.0, "K_theta": 10.0, "Kv": 2.0},
        "field": {"gamma": 0.05, "eta0": 0.8, "eta_min": 0.02},
        "obstacles": [{k: v for k, v in obstacle.items() if v is not None}],
    }
