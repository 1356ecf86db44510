"""The collision meshes of example-robot-data, and sphere distances to them and to their hulls.

Helpers of ``tests/test_meshes.py`` and ``scripts/hull_bounds.py`` (which prints the table of
the same measurements):

- :func:`example_meshes` loads the collision geometry of every example-robot-data URDF that
  vffnull's checks accept (every arm chain the robots offer is a part of one), each mesh file
  loaded once (a cached mesh loader), and yields a :class:`RobotMesh` per distinct mesh file
  and scale: the mesh as loaded, and as vffnull uses it (cleaned,
  :func:`vffnull.model.meshes.clean_geometry_model`);
- :func:`sample_distances` places a mesh at random poses and a sphere at random positions
  around it, and measures with the field's own coal settings
  (:func:`vffnull.field.geometry.geometry_data`) the distance to the mesh and to a convex
  shape, besides the distance to the mesh's nearest vertex computed with numpy from the
  placed vertices (an upper bound of the mesh distance).
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import NamedTuple

import coal
import numpy as np
import pinocchio as pin

from vffnull.errors import ModelError
from vffnull.field.geometry import geometry_data
from vffnull.model.example_robots import example_robot_names
from vffnull.model.meshes import clean_geometry_model
from vffnull.model.robot import resolve_urdf
from vffnull.model.urdf_checks import check_urdf, read_urdf_model


class RobotMesh(NamedTuple):
    """One distinct mesh of a robot's collision geometry.

    Attributes:
        robot: The first robot (URDF stem) found with it.
        link: Its link in that robot.
        raw: Its geometry object as Pinocchio loads it.
        clean: The geometry object vffnull uses (the same as ``raw`` unless cleaned).
    """

    robot: str
    link: str
    raw: pin.GeometryObject
    clean: pin.GeometryObject


class Distances(NamedTuple):
    """Sphere distances at K samples [m], each (K,).

    Attributes:
        shape: To the shape measured (a hull, say).
        mesh: To the mesh (coal, exact).
        vertex: To the mesh's nearest vertex (numpy), less the radius.
        radius: The sphere's radius.
    """

    shape: np.ndarray
    mesh: np.ndarray
    vertex: np.ndarray
    radius: np.ndarray


def example_meshes(per_robot: bool = False) -> Iterator[RobotMesh]:
    """The collision meshes of the example-robot-data URDFs that load.

    Args:
        per_robot: False: each distinct (file, scale) once, with the first robot that has it;
            True: each robot's distinct meshes, robot after robot (a mesh several robots
            share is yielded for each; it is loaded and cleaned once).
    """
    loader = coal.CachedMeshLoader()
    done: dict[tuple[str, tuple[float, ...]], tuple[pin.GeometryObject, pin.GeometryObject]] = {}
    for name in example_robot_names():
        urdf, dirs = resolve_urdf(name)
        try:
            check_urdf(urdf, dirs)
            model = read_urdf_model(urdf)
            collision = pin.buildGeomFromUrdf(
                model, str(urdf), pin.COLLISION, package_dirs=[str(d) for d in dirs],
                mesh_loader=loader,
            )  # fmt: skip
        except (ModelError, RuntimeError, ValueError):
            continue
        mine: dict[tuple[str, tuple[float, ...]], pin.GeometryObject] = {}
        for obj in collision.geometryObjects:
            if isinstance(obj.geometry, coal.BVHModelBase):
                mine.setdefault((obj.meshPath, tuple(np.round(obj.meshScale, 12))), obj)
        fresh = pin.GeometryModel()
        keys = [key for key in mine if key not in done]
        for key in keys:
            fresh.addGeometryObject(mine[key])
        clean_geometry_model(model, fresh)
        for key, after in zip(keys, fresh.geometryObjects, strict=True):
            done[key] = (mine[key].copy(), after.copy())
        for key, obj in mine.items():
            if per_robot or key in keys:
                raw, clean = done[key]
                yield RobotMesh(name, model.frames[obj.parentFrame].name, raw, clean)


def random_pose(rng: np.random.Generator) -> pin.SE3:
    """A random rotation and a translation within 1 m."""
    q = rng.normal(size=4)
    quat = pin.Quaternion(*(q / np.linalg.norm(q)))
    return pin.SE3(quat.matrix(), rng.uniform(-1.0, 1.0, 3))


def sample_distances(
    obj: pin.GeometryObject,
    shape: coal.CollisionGeometry,
    rng: np.random.Generator,
    samples: int,
    exact: bool = True,
) -> Distances:
    """Distances from spheres to a mesh, a shape in the mesh's frame, and the nearest vertex.

    Each sample draws a pose of the object (composed with its placement), a sphere radius in
    [0.01, 0.1] m and a centre around the mesh: in a random direction from the centre of its
    bounding box, at 0 to 3 times the box's half-diagonal (inside the mesh, at its surface and
    up to metres away).

    Args:
        obj: A mesh's geometry object.
        shape: The shape to compare (placed as the mesh).
        rng: The random generator.
        samples: K.
        exact: Whether to compute the exact mesh distances (NaN otherwise).
    """
    V = np.asarray(obj.geometry.vertices(), dtype=float)
    lo, hi = V.min(0), V.max(0)
    centre, half = (lo + hi) / 2, max(float(np.linalg.norm(hi - lo)) / 2, 1e-3)
    gm = pin.GeometryModel()
    ids = [
        gm.addGeometryObject(pin.GeometryObject(n, 0, pin.SE3.Identity(), g))
        for n, g in (("mesh", obj.geometry), ("shape", shape), ("sphere", coal.Sphere(0.05)))
    ]
    gm.addCollisionPair(pin.CollisionPair(ids[0], ids[2]))
    gm.addCollisionPair(pin.CollisionPair(ids[1], ids[2]))
    out = np.full((4, samples), np.nan)
    for k in range(samples):
        M = random_pose(rng) * obj.placement
        r = rng.uniform(0.01, 0.1)
        d = rng.normal(size=3)
        local = centre + d / np.linalg.norm(d) * rng.uniform(0.0, 3.0) * half
        c = M.act(local)
        sphere = coal.Sphere(r)
        gm.geometryObjects[ids[2]].geometry = sphere
        gd = geometry_data(gm)
        gd.oMg[ids[0]] = M
        gd.oMg[ids[1]] = M
        gd.oMg[ids[2]] = pin.SE3(np.eye(3), c)
        placed = V @ M.rotation.T + M.translation
        out[2, k] = float(np.sqrt(np.min(np.sum((placed - c) ** 2, axis=1)))) - r
        out[3, k] = r
        out[0, k] = pin.computeDistance(gm, gd, 1).min_distance
        if exact:
            out[1, k] = pin.computeDistance(gm, gd, 0).min_distance
    return Distances(out[0], out[1], out[2], out[3])


def legacy_hull(obj: pin.GeometryObject) -> coal.CollisionGeometry:
    """The "hull" vffnull built before: coal's ``buildConvexRepresentation``, the mesh's own
    vertices and triangles (not a convex hull)."""
    clone = obj.geometry.clone()
    clone.buildConvexRepresentation(False)
    return clone.convex
