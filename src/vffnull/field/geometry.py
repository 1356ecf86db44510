"""coal queries of the field: its GeometryData settings and the convex hulls of meshes."""

from __future__ import annotations

import warnings
from typing import Any

import coal
import pinocchio as pin

__all__ = ["geometry_data", "hull_object"]

_GJK_TOLERANCE = 1e-9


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


def _convex_hull(mesh: Any) -> Any:
    """The convex hull of a BVH mesh as a coal shape (None if it cannot be built)."""
    try:
        clone = mesh.clone()
        clone.buildConvexRepresentation(False)
        return clone.convex
    except (RuntimeError, ValueError, AttributeError):
        return None


def hull_object(obj: pin.GeometryObject) -> pin.GeometryObject | None:
    """A copy of a mesh's geometry object with the mesh's convex hull as its shape.

    Same joint, frame and placement, named ``"<name>:hull"``; None if ``obj`` is not a mesh
    (BVH) or its hull cannot be built.
    """
    if not isinstance(obj.geometry, coal.BVHModelBase):
        return None
    hull = _convex_hull(obj.geometry)
    if hull is None:
        return None
    return pin.GeometryObject(
        f"{obj.name}:hull", obj.parentJoint, obj.parentFrame, obj.placement, hull
    )
