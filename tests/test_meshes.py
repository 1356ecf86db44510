"""Mesh geometry the field can trust (issue 13, items 1, 2 and 7).

- Convex hulls (:func:`vffnull.field.geometry.hull_object`) are true lower bounds of the mesh
  distances on every collision mesh of example-robot-data: below the distance to the mesh's
  nearest vertex (an upper bound) and below coal's exact mesh distance, at random poses and
  sphere positions (``tests/robot_meshes.py``; ``scripts/hull_bounds.py`` prints the table).
  The construction used before (coal's ``buildConvexRepresentation``) fails the same check.
- Zero-area triangles gave a contact (exactly -radius) with spheres metres away; meshes are
  cleaned at load (:mod:`vffnull.model.meshes`), and on romeo, alex_nub_hands and tiago_pro a
  sphere 0.5 m from a link is measured 0.5 m or more away, below the nearest vertex. The
  default (deferring) mode gives the same distances and torque as computing every pair.
- Links without collision geometry are named by a warning at load and in the summary, and
  ``field.geometry = "visual"`` lets the field measure their visual meshes.
"""

from __future__ import annotations

import dataclasses
import logging
import zlib
from pathlib import Path

import coal
import numpy as np
import pinocchio as pin
import pytest
from robot_meshes import RobotMesh, example_meshes, legacy_hull, sample_distances
from scipy.spatial import ConvexHull

import vffnull.field.force_field as force_field
import vffnull.model.robot as robot_module
from vffnull.app.runner import build_run, simulate_run
from vffnull.app.summary import compute_summary
from vffnull.errors import ModelError, ScenarioError
from vffnull.field import FieldParams, ForceField
from vffnull.field.geometry import MAX_HULL_DEGREE, compute_convex_hull, hull_object
from vffnull.model.meshes import (
    clean_geometry_model,
    compute_clean_mesh,
    links_without_collision,
    mesh_from_arrays,
    visual_collision_model,
)
from vffnull.model.robot import Robot, load_robot
from vffnull.obstacles.obstacle import Obstacle
from vffnull.obstacles.trajectory import Trajectory
from vffnull.scenario import load_scenario

# robots whose meshes had zero-area triangles, and the tip of an arm chain through them
DEGENERATE = {
    "romeo": "l_wrist",
    "alex_nub_hands": "LeftWristRollLink",
    "tiago_pro": "arm_left_7_link",
}
PARAMS = FieldParams(gamma=0.002, eta0=0.15, eta_min=0.01)
RADIUS = 0.05


@pytest.fixture(scope="module")
def meshes() -> list[RobotMesh]:
    return list(example_meshes())


def _hull_refused(vertices: np.ndarray) -> bool:
    """Whether coal cannot hold the hull of these points: flat, or a vertex of too many edges."""
    centred = vertices - vertices.mean(0)
    if len(vertices) < 4 or np.linalg.matrix_rank(centred) < 3:
        return True
    degree = [len(set(row)) for row in _neighbours(ConvexHull(vertices).simplices).values()]
    return max(degree) > MAX_HULL_DEGREE


def _neighbours(faces: np.ndarray) -> dict[int, list[int]]:
    out: dict[int, list[int]] = {}
    for a, b, c in faces.tolist():
        for u, v, w in ((a, b, c), (b, c, a), (c, a, b)):
            out.setdefault(u, []).extend((v, w))
    return out


# --- item 1: hull distances are lower bounds --------------------------------------------------


def test_hulls_are_lower_bounds_on_every_example_robot_data_mesh(meshes: list[RobotMesh]) -> None:
    """Every distinct collision mesh (file and scale) of every URDF that loads: the hull's
    distance is at most the nearest vertex's and the exact mesh distance (+1e-8 m: the
    exact distance is GJK's over the mesh's triangles, which came out 1.1e-9 m apart in two
    processes on the same inputs; the defects this test guards against were 0.1-0.6 m)."""
    files = {Path(m.raw.meshPath).name for m in meshes}
    assert len(meshes) > 300 and {"forearm.stl", "upperarm.stl", "LWristPitch.dae"} <= files
    failures, refused = [], []
    for m in meshes:
        hull = hull_object(m.clean)
        if hull is None:
            assert _hull_refused(np.asarray(m.clean.geometry.vertices())), (m.robot, m.link)
            refused.append(f"{m.robot}:{m.link}")
            continue
        rng = np.random.default_rng(zlib.crc32(m.raw.meshPath.encode()))
        d = sample_distances(m.clean, hull.geometry, rng, 6)
        above_vertex = float(np.max(d.shape - d.vertex))
        above_mesh = float(np.max(d.shape - d.mesh))
        if above_vertex > 1e-9 or above_mesh > 1e-8:
            failures.append((m.robot, m.link, above_vertex, above_mesh))
    assert not failures, failures
    assert len(refused) <= 1, refused  # centauro's pelvis (a vertex of 566 edges)


def test_the_former_hull_breaks_the_bound(meshes: list[RobotMesh]) -> None:
    """coal's buildConvexRepresentation, vffnull's hull before: the same check fails by tens
    of centimetres on the UR10's forearm (its support function stops at local maxima)."""
    forearm = next(m for m in meshes if m.raw.meshPath.endswith("ur10/collision/forearm.stl"))
    rng = np.random.default_rng(zlib.crc32(b"former-hull"))
    d = sample_distances(forearm.raw, legacy_hull(forearm.raw), rng, 40, exact=False)
    assert np.max(d.shape - d.vertex) > 0.2
    rng = np.random.default_rng(zlib.crc32(b"former-hull"))
    hull = hull_object(forearm.clean)
    assert hull is not None
    d = sample_distances(forearm.clean, hull.geometry, rng, 40, exact=False)
    assert np.max(d.shape - d.vertex) <= 1e-9


def test_the_hull_has_the_vertices_of_scipys_hull(meshes: list[RobotMesh]) -> None:
    """The UR10 upper arm: the former 'hull' kept all 622 vertices, scipy's hull has 169."""
    upper = next(m for m in meshes if m.raw.meshPath.endswith("ur10/collision/upperarm.stl"))
    V = np.asarray(upper.clean.geometry.vertices())
    hull = compute_convex_hull(V)
    assert hull is not None
    assert len(V) == 622 and legacy_hull(upper.raw).num_points == 622
    assert hull.shape.num_points == len(ConvexHull(V).vertices) == 169
    assert np.max(V @ hull.equations[:, :3].T + hull.equations[:, 3]) <= 1e-12


def test_flat_or_tiny_point_sets_have_no_hull() -> None:
    """Points on a plane (on which coal's own qhull call crashes the process) or fewer than 4:
    no hull, and the mesh is queried exactly."""
    rng = np.random.default_rng(0)
    flat = np.c_[rng.normal(size=(50, 2)), np.zeros(50)]
    assert compute_convex_hull(flat) is None
    assert compute_convex_hull(flat[:3]) is None
    mesh = mesh_from_arrays(flat, np.array([[0, 1, 2], [2, 3, 4]]))
    assert hull_object(pin.GeometryObject("flat", 0, pin.SE3.Identity(), mesh)) is None


# --- item 2: zero-area triangles ----------------------------------------------------------------

# a unit square in z = 0 (two triangles) with a zero-area triangle along its edge y = 0
SQUARE = np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0.5, 0, 0]])
SQUARE_FACES = np.array([[0, 1, 2], [0, 2, 3], [0, 4, 1]])


def _sphere_distance(mesh: coal.CollisionGeometry, centre: np.ndarray, radius: float) -> float:
    req, res = coal.DistanceRequest(), coal.DistanceResult()
    tf = coal.Transform3s(np.eye(3), np.asarray(centre, dtype=float))
    return coal.distance(mesh, coal.Transform3s(), coal.Sphere(radius), tf, req, res)


def test_a_zero_area_triangle_gives_a_false_contact_until_cleaned() -> None:
    """A sphere 0.5 m beyond the square's edge: coal reports exactly -radius (a contact) on the
    mesh with the zero-area triangle, 0.5 - radius once it is cleaned."""
    centre, r = np.array([0.5, -0.5, 0.0]), 0.05
    raw = mesh_from_arrays(SQUARE, SQUARE_FACES)
    assert _sphere_distance(raw, centre, r) == -r
    clean = compute_clean_mesh(SQUARE, SQUARE_FACES)
    assert (clean.merged, clean.dropped, len(clean.triangles)) == (0, 1, 2)
    cleaned = mesh_from_arrays(clean.vertices, clean.triangles)
    assert _sphere_distance(cleaned, centre, r) == pytest.approx(0.5 - r, abs=1e-12)
    # the vertices are all kept (the hull is unchanged)
    assert {tuple(v) for v in clean.vertices} == {tuple(v) for v in SQUARE}


def test_cleaning_merges_duplicates_and_drops_only_degenerate_triangles() -> None:
    V = np.array(
        [[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 0, 0], [2, 0, 0], [0.5, 1e-13, 0], [0.5, 1e-9, 0]]
    )
    F = np.array(
        [
            [0, 1, 2],  # good
            [0, 3, 2],  # good: vertex 3 duplicates vertex 1
            [0, 1, 3],  # two positions the same: zero area
            [0, 1, 4],  # collinear: zero area
            [0, 1, 5],  # height 1e-13 of its length: degenerate
            [0, 1, 6],  # height 1e-9: kept
            [2, 2, 1],  # repeated index
        ]
    )
    clean = compute_clean_mesh(V, F)
    assert (clean.merged, clean.dropped, len(clean.vertices)) == (1, 4, 6)
    kept = {tuple(sorted(tuple(clean.vertices[i]) for i in t)) for t in clean.triangles}
    assert kept == {
        ((0.0, 0.0, 0.0), (0.0, 1.0, 0.0), (1.0, 0.0, 0.0)),
        ((0.0, 0.0, 0.0), (0.5, 1e-9, 0.0), (1.0, 0.0, 0.0)),
    }
    assert len(clean.triangles) == 3  # the first two are the same triangle now


def test_a_mesh_of_zero_area_triangles_only_is_refused() -> None:
    model = pin.Model()
    gm = pin.GeometryModel()
    line = mesh_from_arrays(SQUARE[[0, 1, 4]], np.array([[0, 2, 1]]))
    obj = pin.GeometryObject("rod_0", 0, 0, pin.SE3.Identity(), line)
    obj.meshPath = "/meshes/rod.stl"
    gm.addGeometryObject(obj)
    with pytest.raises(ModelError) as info:
        clean_geometry_model(model, gm)
    assert str(info.value).startswith(
        "link 'universe': collision mesh 'rod_0' (/meshes/rod.stl) has no triangle of nonzero "
        "area (1 degenerate triangles)"
    )


def _far_spheres(robot: Robot, q: np.ndarray, rng: np.random.Generator, directions: int):
    """For each link and some directions: a sphere (radius 5 cm) whose centre is at least
    0.55 m from every point of the link's meshes (beyond their bounding ball); yields (link
    index, centre, distance from the link's nearest vertex - radius)."""
    data = robot.model.createData()
    pin.forwardKinematics(robot.model, data, q)
    gd = pin.GeometryData(robot.collision_model)
    pin.updateGeometryPlacements(robot.model, data, robot.collision_model, gd)
    for i, indices in enumerate(robot.link_geometries().values()):
        world = []
        for k in indices:
            obj = robot.collision_model.geometryObjects[k]
            if isinstance(obj.geometry, coal.BVHModelBase):
                M = gd.oMg[k]
                world.append(np.asarray(obj.geometry.vertices()) @ M.rotation.T + M.translation)
        if not world:
            continue
        V = np.concatenate(world)
        lo, hi = V.min(0), V.max(0)
        mid, half = (lo + hi) / 2, np.linalg.norm(hi - lo) / 2
        for _ in range(directions):
            u = rng.normal(size=3)
            centre = mid + u / np.linalg.norm(u) * (half + 0.5 + RADIUS)
            nearest = float(np.sqrt(np.min(np.sum((V - centre) ** 2, axis=1))))
            yield i, centre, nearest - RADIUS


# rotations that move coordinates exactly (permutations and signs): a zero-area triangle of
# distinct collinear vertices keeps an exactly zero normal under them (under others the
# rounding usually gives it one), as at a configuration whose link frames are axis-aligned
AXIS_ROTATIONS = (np.eye(3), np.array([[0.0, -1, 0], [0, 0, 1], [-1, 0, 0]]))


def _mesh_frame_distances(robot: Robot, rng: np.random.Generator):
    """Each collision mesh alone, at axis-aligned rotations about its origin, with a sphere
    0.55 m or more from it: yields (link, mesh, distance, nearest vertex distance - radius)."""
    req = coal.DistanceRequest()
    req.gjk_tolerance = 1e-9
    for obj in robot.collision_model.geometryObjects:
        if not isinstance(obj.geometry, coal.BVHModelBase):
            continue
        for R in AXIS_ROTATIONS:
            V = np.asarray(obj.geometry.vertices()) @ R.T
            lo, hi = V.min(0), V.max(0)
            mid, half = (lo + hi) / 2, np.linalg.norm(hi - lo) / 2
            for _ in range(2):
                u = rng.normal(size=3)
                centre = mid + u / np.linalg.norm(u) * (half + 0.5 + RADIUS)
                nearest = float(np.sqrt(np.min(np.sum((V - centre) ** 2, axis=1))))
                tf = coal.Transform3s(np.eye(3), centre)
                res = coal.DistanceResult()
                d = coal.distance(
                    obj.geometry, coal.Transform3s(R, np.zeros(3)), coal.Sphere(RADIUS), tf,
                    req, res,
                )  # fmt: skip
                link = robot.model.frames[obj.parentFrame].name
                yield link, obj.name, d, nearest - RADIUS


def _ball() -> Obstacle:
    return Obstacle("ball", "sphere", Trajectory.constant([0.0, 0.0, 0.0]), radius=RADIUS)


def _field_distances(robot: Robot, q: np.ndarray, rng: np.random.Generator, directions: int):
    """The field's distance of each link to a sphere half a metre from it: yields (link,
    distance, nearest vertex distance - radius)."""
    field = ForceField(robot, [_ball()], PARAMS)
    data = robot.model.createData()
    pin.computeJointJacobians(robot.model, data, q)
    for i, centre, nearest in _far_spheres(robot, q, rng, directions):
        yield field.link_names[i], field.compute(data, centre[None, :]).eta[i, 0], nearest


@pytest.mark.parametrize("name", list(DEGENERATE))
def test_no_false_contact_half_a_metre_from_any_link(name: str) -> None:
    """At a random configuration (the field's distances), and each mesh alone at axis-aligned
    rotations: every distance to a sphere 0.55 m or more from a link is at least 0.5 m, and at
    most the nearest vertex's."""
    robot = load_robot(name, DEGENERATE[name], "xyz")
    rng = np.random.default_rng(zlib.crc32(name.encode()))
    found = list(_field_distances(robot, robot.random_configuration(rng), rng, 2))
    found += [(link, d, nearest) for link, _, d, nearest in _mesh_frame_distances(robot, rng)]
    assert len(found) >= 2 * 8 + 4 * 8
    wrong = [(link, d, v) for link, d, v in found if not 0.5 - 1e-9 <= d <= v + 1e-9]
    assert not wrong, wrong


def test_without_the_cleaning_the_check_fails(monkeypatch: pytest.MonkeyPatch) -> None:
    """The meshes as loaded: alex_nub_hands' seven arm links at the neutral configuration (some
    of their zero-area triangles repeat a position), and romeo's wrists and fingers in their
    own frames, are reported at exactly -radius from a sphere half a metre away (the field
    querying the sphere itself: its centre alone, through which the field queries meshes, is
    not caught by these triangles)."""
    monkeypatch.setattr(robot_module, "prepare_collision_geometry", lambda *args, **kwargs: None)
    monkeypatch.setattr(force_field, "_USE_CORES", False)
    alex = load_robot("alex_nub_hands", DEGENERATE["alex_nub_hands"], "xyz")
    rng = np.random.default_rng(zlib.crc32(b"alex_nub_hands"))
    found = _field_distances(alex, alex.neutral(), rng, 4)
    contacts = {link for link, d, _ in found if d == -RADIUS}
    arm = ("ShoulderPitchLink", "ShoulderYawLink", "ElbowPitchLink", "WristRollLink")
    degenerate = {f"{side}{link}" for side in ("Left", "Right") for link in arm}
    assert contacts <= degenerate - {"RightShoulderPitchLink"} and len(contacts) >= 5, contacts
    romeo = load_robot("romeo", DEGENERATE["romeo"], "xyz")
    rng = np.random.default_rng(zlib.crc32(b"romeo"))
    contacts = {link for link, _, d, _ in _mesh_frame_distances(romeo, rng) if d == -RADIUS}
    assert {"l_wrist", "r_wrist", "LFinger21Link"} <= contacts


@pytest.mark.parametrize("name", list(DEGENERATE))
def test_deferred_distances_are_exact_and_never_cross_eta0(
    name: str, caplog: pytest.LogCaptureFixture
) -> None:
    """The default mode (hull bounds defer mesh queries): at random configurations with a
    sphere near the arm, the distances and the torque are those of computing every pair, and
    no deferred pair turns out within eta0 (no warning)."""
    robot = load_robot(name, DEGENERATE[name], "xyz")
    field = ForceField(robot, [_ball()], PARAMS)
    rng = np.random.default_rng(zlib.crc32(b"defer" + name.encode()))
    data = robot.model.createData()
    gd = pin.GeometryData(robot.collision_model)
    bounded = 0
    with caplog.at_level(logging.WARNING, logger="vffnull.field"):
        for _ in range(12):
            q = robot.random_configuration(rng)
            pin.computeJointJacobians(robot.model, data, q)
            pin.updateGeometryPlacements(robot.model, data, robot.collision_model, gd)
            k = rng.integers(len(robot.collision_model.geometryObjects))
            centre = gd.oMg[int(k)].translation + rng.uniform(-0.2, 0.2, 3)
            lazy = field.compute(data, centre[None, :], q=q)
            full = field.compute(data, centre[None, :])
            bounded += lazy.pairs.n_bounded
            np.testing.assert_array_equal(lazy.eta, full.eta)
            np.testing.assert_allclose(lazy.tau_e, full.tau_e, rtol=1e-12, atol=1e-12)
    assert bounded > 0
    assert not [r for r in caplog.records if "convex hull" in r.getMessage()]


def test_a_failed_hull_bound_is_never_used_again(
    panda: Robot, monkeypatch: pytest.MonkeyPatch, caplog: pytest.LogCaptureFixture
) -> None:
    """With a hull margin that makes every hull 'prove' its mesh beyond eta0, the pairs within
    eta0 are deferred at the first step (a warning when read, the torque without them); from
    the next step on those meshes are queried exactly and the torque is the exact one."""
    field = ForceField(panda, [_ball()], PARAMS)
    q = panda.neutral()
    data = panda.model.createData()
    pin.computeJointJacobians(panda.model, data, q)
    gd = pin.GeometryData(panda.collision_model)
    pin.updateGeometryPlacements(panda.model, data, panda.collision_model, gd)
    link = field.link_names.index("panda_link4")
    k = panda.link_geometries()["panda_link4"][0]
    centre = (gd.oMg[k].translation + np.array([0.0, 0.0, 0.2]))[None, :]
    exact = field.compute(data, centre)
    assert exact.active[link, 0]
    monkeypatch.setattr(force_field, "_HULL_MARGIN", -10.0)
    with caplog.at_level(logging.WARNING, logger="vffnull.field"):
        first = field.compute(data, centre, q=q)
        assert not np.allclose(first.tau_e, exact.tau_e)
        first.arrays()  # the deferred pairs are computed: within eta0
        assert any("from now on" in r.getMessage() for r in caplog.records)
        moved = centre + np.array([0.0, 0.01, 0.0])
        second = field.compute(data, moved, q=q)
    reference = ForceField(panda, [_ball()], PARAMS).compute(data, moved)
    np.testing.assert_array_equal(second.tau_e, reference.tau_e)
    assert second.active[link, 0]


# --- item 7: links without collision geometry -----------------------------------------------


def test_links_without_collision_are_named_at_load(caplog: pytest.LogCaptureFixture) -> None:
    with caplog.at_level(logging.WARNING, logger="vffnull.model"):
        robot = load_robot("z1", "link06", "xyz")
    missing = links_without_collision(robot.model, robot.collision_model, robot.visual_model)
    assert missing == ("link01", "link05")
    messages = [r.getMessage() for r in caplog.records if r.levelno == logging.WARNING]
    assert len(messages) == 1
    assert messages[0].endswith(
        "2 moving link(s) have visual but no collision geometry, which the force field "
        'ignores: link01, link05; set field.geometry = "visual" to measure their visual meshes'
    )
    assert "link01" not in ForceField(robot, [_ball()], PARAMS).link_names


def test_visual_geometry_lets_the_field_see_those_links() -> None:
    """z1's link01 and link05 have only visual meshes: the field on the collision geometry has
    no pair for them; on the visual geometry it has, and a sphere at link05's centre is in
    contact with it."""
    robot = load_robot("z1", "link06", "xyz")
    triangles = [obj.geometry.num_tris for obj in robot.visual_model.geometryObjects]
    visual = dataclasses.replace(
        robot, collision_model=visual_collision_model(robot.model, robot.visual_model)
    )
    # the robot's visual model is left as it was
    assert [obj.geometry.num_tris for obj in robot.visual_model.geometryObjects] == triangles
    seen = ForceField(visual, [_ball()], PARAMS)
    blind = ForceField(robot, [_ball()], PARAMS)
    assert {"link01", "link05"} <= set(seen.link_names) - set(blind.link_names)
    assert len(robot.visual_model.geometryObjects) == len(visual.collision_model.geometryObjects)
    q = robot.neutral()
    data = robot.model.createData()
    pin.computeJointJacobians(robot.model, data, q)
    gd = pin.GeometryData(visual.collision_model)
    pin.updateGeometryPlacements(robot.model, data, visual.collision_model, gd)
    k = next(
        k
        for k, obj in enumerate(visual.collision_model.geometryObjects)
        if robot.model.frames[obj.parentFrame].name == "link05"
    )
    V = np.asarray(visual.collision_model.geometryObjects[k].geometry.vertices())
    M = gd.oMg[k]
    centre = M.act((V.min(0) + V.max(0)) / 2)[None, :]
    assert seen.compute(data, centre).eta[seen.link_names.index("link05"), 0] < 0


Z1_SCENARIO = """
name = "z1_ball"
duration = 0.02
[robot]
example_robot = "z1"
tip = "link06"
task = "xyz"
q0 = [0.0, 1.0, -1.0, 0.0, 0.0, 0.0]
[reference]
position = [0.3, 0.0, 0.3]
[controller]
rate_hz = 1000.0
Ks = 5.0
Kp = { rate = 20.0 }
K_theta = { rate = 20.0 }
Kv = { omega = 10.0 }
[field]
gamma = 0.002
eta0 = 0.15
eta_min = 0.01
%s
[[obstacles]]
name = "ball"
shape = "sphere"
radius = 0.04
position = [2.0, 0.0, 0.5]
"""


@pytest.mark.parametrize(
    ("key", "expected"), [("", ["link01", "link05"]), ('geometry = "visual"', [])]
)
def test_the_summary_lists_links_without_collision(
    tmp_path: Path, key: str, expected: list[str], caplog: pytest.LogCaptureFixture
) -> None:
    """... and the load warns of them only when the field does not measure the visual meshes."""
    path = tmp_path / "z1.toml"
    path.write_text(Z1_SCENARIO % key, encoding="utf-8")
    scenario = load_scenario(path)
    assert scenario.field.geometry == ("visual" if key else "collision")
    assert scenario.raw["field"]["geometry"] == scenario.field.geometry
    with caplog.at_level(logging.WARNING, logger="vffnull.model"):
        run = build_run(scenario)
    warned = [r.getMessage() for r in caplog.records if "no collision geometry" in r.getMessage()]
    assert len(warned) == (0 if key else 1), warned
    result = simulate_run(run)
    summary = compute_summary(run, result)
    assert summary["links_without_collision"] == expected
    assert ("link05" in run.field.link_names) == bool(key)
    assert ("link05" in summary["min_clearance_per_link_m"]) == bool(key)
    # the run's robot keeps its own collision model (a sweep reuses it)
    assert links_without_collision(
        run.robot.model, run.robot.collision_model, run.robot.visual_model
    ) == ("link01", "link05")


def test_an_unknown_field_geometry_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "z1.toml"
    path.write_text(Z1_SCENARIO % 'geometry = "visuals"', encoding="utf-8")
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    message = str(info.value)
    assert "field.geometry" in message and "'collision'" in message and "'visual'" in message
