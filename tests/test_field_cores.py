"""Mesh distances to spheres and capsules through their cores (vffnull.field.cores).

The field queries a mesh against a sphere's centre or a capsule's axis and subtracts the
radius (coal's mesh-shape distance is slow for a ball: its bounding volume is loose by about
the radius). Checked here: the same distances, witness points, normals, forces and torques as
querying the obstacles themselves, within 1e-12, on the Panda, Kinova and UR5 at random
configurations with obstacles near, at and into their links (the contact fallback), with and
without deferral; the same run of the Kinova scenario either way; no core for a box or a
cylinder.
"""

from __future__ import annotations

import zlib
from pathlib import Path

import coal
import numpy as np
import pinocchio as pin
import pytest

import vffnull.field.force_field as force_field
from vffnull.app.runner import build_run, simulate_run
from vffnull.field import FieldParams, ForceField
from vffnull.field.cores import CORE_MARGIN, obstacle_core
from vffnull.model.robot import Robot, load_robot
from vffnull.obstacles.obstacle import Obstacle
from vffnull.obstacles.trajectory import Trajectory
from vffnull.scenario import load_scenario

PARAMS = FieldParams(gamma=0.01, eta0=0.15, eta_min=0.01)
ROBOTS = {"panda": "panda_hand", "kinova": "j2s6s200_end_effector", "ur5_robot": "tool0"}
TOLERANCE = 1e-12


def _obstacles() -> list[Obstacle]:
    origin = Trajectory.constant([0.0, 0.0, 0.0])
    return [
        Obstacle("ball", "sphere", origin, radius=0.04),
        Obstacle("rod", "capsule", origin, radius=0.03, length=0.2),
    ]


def _fields(robot: Robot, monkeypatch: pytest.MonkeyPatch) -> tuple[ForceField, ForceField]:
    """The field through the cores, and the field querying the obstacles themselves."""
    cored = ForceField(robot, _obstacles(), PARAMS)
    with monkeypatch.context() as m:
        m.setattr(force_field, "_USE_CORES", False)
        plain = ForceField(robot, _obstacles(), PARAMS)
    return cored, plain


def _assert_same(a, b) -> None:
    """Distances [m], witness points [m] and normals within 1e-12; forces [N] and torques
    [N m] (up to 1e4 in contact, saturated) within 1e-12 of their largest."""
    scale = TOLERANCE * max(1.0, float(np.abs(b.tau_e).max()))
    np.testing.assert_allclose(a.tau_e, b.tau_e, rtol=0, atol=scale)
    x, y = a.arrays(), b.arrays()
    scale = TOLERANCE * max(1.0, float(np.abs(y.force).max()))
    np.testing.assert_allclose(x.force, y.force, rtol=0, atol=scale)
    for key in ("eta", "witness_link", "witness_obstacle", "normal", "clearance"):
        np.testing.assert_allclose(getattr(x, key), getattr(y, key), rtol=0, atol=TOLERANCE)


@pytest.mark.parametrize("name", list(ROBOTS))
def test_the_cores_give_the_obstacles_distances(name: str, monkeypatch: pytest.MonkeyPatch) -> None:
    """At random configurations, each obstacle placed near a link's mesh (within eta0, at a
    few mm, in contact, inside): distances, witness points, normals, forces and tau_e are
    those of querying the obstacles themselves, within 1e-12, deferred or not; the contact
    cases fall back to the obstacle itself."""
    robot = load_robot(name, ROBOTS[name], "xyz")
    cored, plain = _fields(robot, monkeypatch)
    assert {"obstacle:ball:core", "obstacle:rod:core"} <= {
        o.name for o in cored.geometry_model.geometryObjects
    }
    rng = np.random.default_rng(zlib.crc32(b"cores" + name.encode()))
    data = robot.model.createData()
    gd = pin.GeometryData(robot.collision_model)
    meshes = [
        k
        for k, o in enumerate(robot.collision_model.geometryObjects)
        if isinstance(o.geometry, coal.BVHModelBase)
    ]
    near = contact = fallbacks = 0
    for _ in range(10):
        q = robot.random_configuration(rng)
        pin.computeJointJacobians(robot.model, data, q)
        pin.updateGeometryPlacements(robot.model, data, robot.collision_model, gd)
        for gap in (0.1, 0.005, -0.01):
            # an obstacle centre `gap` beyond the obstacle's radius from a mesh vertex
            k = int(rng.choice(meshes))
            V = np.asarray(robot.collision_model.geometryObjects[k].geometry.vertices())
            M = gd.oMg[k]
            vertex = M.act(V[rng.integers(len(V))])
            u = rng.normal(size=3)
            centre = vertex + u / np.linalg.norm(u) * (0.04 + gap)
            positions = np.array([centre, centre + rng.uniform(-0.05, 0.05, 3)])
            _assert_same(cored.compute(data, positions), plain.compute(data, positions))
            lazy = cored.compute(data, positions, q=q)
            fallbacks += len(set(cored.last_pairs) - set(cored._meshes._cores))
            _assert_same(lazy, plain.compute(data, positions, q=q))
            eta = lazy.eta
            near += int(np.sum(eta <= PARAMS.eta0))
            contact += int(np.sum(eta <= CORE_MARGIN))
    assert near >= 20 and contact >= 1 and fallbacks >= 1, (near, contact, fallbacks)


def test_a_run_is_the_same_through_the_cores(monkeypatch: pytest.MonkeyPatch) -> None:
    """The Kinova scenario in exact mode, 0.2 s: every logged series within 1e-12 of the run
    that queries the sphere itself."""
    scenario = load_scenario(
        Path(__file__).parent / "data" / "kinova_sphere.toml", ['field.meshes="exact"']
    )
    cored = simulate_run(build_run(scenario), duration=0.2)
    with monkeypatch.context() as m:
        m.setattr(force_field, "_USE_CORES", False)
        plain = simulate_run(build_run(scenario), duration=0.2)
    assert cored.status == plain.status == "ok"
    for key, series in plain.series.items():
        if np.asarray(series).dtype.kind == "f":
            np.testing.assert_allclose(cored.series[key], series, rtol=0, atol=TOLERANCE)
    assert cored.metrics.min_clearance_per_link.tolist() == pytest.approx(
        plain.metrics.min_clearance_per_link.tolist(), abs=TOLERANCE
    )


def test_only_spheres_and_capsules_have_cores() -> None:
    core, radius = obstacle_core(coal.Sphere(0.04)) or (None, 0.0)
    assert isinstance(core, coal.Sphere) and core.radius == 0.0 and radius == 0.04
    core, radius = obstacle_core(coal.Capsule(0.03, 0.2)) or (None, 0.0)
    assert isinstance(core, coal.Capsule) and core.radius == 0.0 and radius == 0.03
    assert core.halfLength == pytest.approx(0.1, abs=1e-15)
    assert obstacle_core(coal.Box(0.1, 0.1, 0.1)) is None
    assert obstacle_core(coal.Cylinder(0.04, 0.2)) is None
    assert obstacle_core(coal.Sphere(0.0)) is None
