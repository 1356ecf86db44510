"""coal queries of the field: its GeometryData settings and the convex hulls of meshes.

A mesh's convex hull is computed by qhull (scipy) from the mesh's vertices as loaded (the
URDF's scale is already applied to them) and handed to coal as a ``Convex`` of its vertices and
faces: it contains every vertex, so its distance is a true lower bound of the mesh's, which the
field relies on to defer mesh queries (see :mod:`vffnull.field`).

coal's own ``buildConvexRepresentation``, used before, is not a hull: it keeps every vertex and
the mesh's own triangles as the faces of a "convex", and coal's support function, which on
shapes of more than 32 vertices climbs from a vertex to its neighbours along those faces, stops
at a local maximum of a non-convex mesh: that "hull" was short of the mesh, its distances
exceeded the distance to the mesh's nearest vertex by up to 0.9 m (``scripts/hull_bounds.py``).
"""

from __future__ import annotations

import logging
import warnings
from typing import NamedTuple

import coal
import numpy as np
import pinocchio as pin
from scipy.spatial import ConvexHull, QhullError

__all__ = [
    "HULL_TOLERANCE",
    "MAX_HULL_DEGREE",
    "ConvexHullShape",
    "compute_convex_hull",
    "geometry_data",
    "hull_object",
]

_GJK_TOLERANCE = 1e-9
_LOG = logging.getLogger("vffnull.field")

HULL_TOLERANCE = 1e-9
"""How far [m] a mesh vertex may lie outside its convex hull's faces (qhull's rounding)."""

MAX_HULL_DEGREE = 255
"""The most edges a hull vertex may have: coal stores a vertex's neighbour count in a byte."""


class ConvexHullShape(NamedTuple):
    """The convex hull of a mesh's vertices.

    Attributes:
        shape: The hull as a coal ``Convex`` (its vertices and triangulated faces; coal's
            support function climbs its edges, exact on a convex polytope).
        vertices: The hull's vertices [m], mesh frame, (H, 3).
        equations: Its faces' planes ``n . x + d <= 0`` inside, unit n, (F, 4).
        excess: How far [m] the mesh's vertices that qhull found on a face but did not keep
            as hull vertices lie outside that face, at most (>= 0, <=
            :data:`HULL_TOLERANCE`).
    """

    shape: coal.Convex
    vertices: np.ndarray
    equations: np.ndarray
    excess: float


def geometry_data(gm: pin.GeometryModel) -> pin.GeometryData:
    """GeometryData for the field's queries: GJK tolerance 1e-9, no cached initial guess."""
    gd = pin.GeometryData(gm)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        for req in gd.distanceRequests:
            req.gjk_tolerance = _GJK_TOLERANCE
            req.gjk_initial_guess = coal.GJKInitialGuess.DefaultGuess
            req.enable_cached_gjk_guess = False
    return gd


def compute_convex_hull(vertices: np.ndarray) -> ConvexHullShape | None:
    """The convex hull of points, as a coal shape.

    Args:
        vertices: The points [m], (N, 3) (a mesh's vertices, in its own frame).

    Every point lies inside the hull: qhull leaves the points that are not vertices inside
    its faces' outer planes, within rounding of the faces (those on a face are checked);
    ``tests/test_meshes.py`` measures it on every mesh of example-robot-data.

    Returns:
        The hull; None if the points span no volume (fewer than 4, or all on a plane), if
        the hull qhull found leaves a point more than :data:`HULL_TOLERANCE` outside, or if
        coal cannot hold it (a hull vertex with more than :data:`MAX_HULL_DEGREE` edges).
    """
    V = np.asarray(vertices, dtype=float).reshape(-1, 3)
    if len(V) < 4 or not np.all(np.isfinite(V)):
        return None
    try:
        hull = ConvexHull(V)
    except (QhullError, ValueError):
        return None
    keep = hull.vertices
    index = np.full(len(V), -1, dtype=np.int64)
    index[keep] = np.arange(len(keep))
    faces = index[hull.simplices]
    equations = np.array(hull.equations, dtype=float)
    # qhull leaves every other point below the outer planes; those kept as "coplanar" lie
    # nearest to a face: how far out they lie is checked
    excess = 0.0
    if len(hull.coplanar):
        point, face = hull.coplanar[:, 0], hull.coplanar[:, 1]
        n = equations[face]
        excess = max(0.0, float(np.max(np.sum(V[point] * n[:, :3], axis=1) + n[:, 3])))
    if excess > HULL_TOLERANCE:
        return None
    points = coal.StdVec_Vec3s()
    for p in V[keep]:
        points.append(p)
    triangles = coal.StdVec_Triangle()
    for a, b, c in faces.tolist():
        triangles.append(coal.Triangle(a, b, c))
    try:
        shape = coal.Convex(points, triangles)
    except RuntimeError:
        # coal keeps at most MAX_HULL_DEGREE neighbours per vertex ("Too many neighbors")
        return None
    return ConvexHullShape(shape, V[keep], equations, excess)


def hull_object(obj: pin.GeometryObject) -> pin.GeometryObject | None:
    """A copy of a mesh's geometry object with the mesh's convex hull as its shape.

    Same joint, frame and placement, named ``"<name>:hull"``; the hull contains every vertex
    of the mesh (see :func:`compute_convex_hull`), so its distance to any shape is at most the
    mesh's. None if ``obj`` is not a mesh (BVH) or its hull cannot be built (a flat mesh, a
    warning for the rest).
    """
    if not isinstance(obj.geometry, coal.BVHModelBase):
        return None
    vertices = np.asarray(obj.geometry.vertices(), dtype=float)
    hull = compute_convex_hull(vertices)
    if hull is None:
        if len(vertices) >= 4 and np.linalg.matrix_rank(vertices - vertices.mean(0)) == 3:
            _LOG.warning(
                "mesh %s (%s): its convex hull could not be built; its distances are exact",
                obj.name,
                obj.meshPath,
            )
        return None
    return pin.GeometryObject(
        f"{obj.name}:hull", obj.parentJoint, obj.parentFrame, obj.placement, hull.shape
    )
