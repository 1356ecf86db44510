"""The robot's pinocchio geometry objects and the obstacles as three.js objects."""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from vffnull.viz.viewer.commands import _col_major
from vffnull.viz.viewer.data import ObstacleShape
from vffnull.viz.viewer.geometry import (
    _Y_TO_Z,
    _box_geom,
    _buffer_geom,
    _cylinder_geom,
    _Ids,
    _material,
    _mesh_object,
    _sphere_geom,
    _triangles,
    capsule_mesh,
)
from vffnull.viz.viewer.style import ViewerStyle

__all__: list[str] = []


_MESH_SUFFIXES = (".dae", ".stl", ".obj")


def _robot_material(ids: _Ids, style: ViewerStyle, go: Any) -> dict[str, Any]:
    rgba: Sequence[float] | None = style.robot_color
    if rgba is None:
        rgba = [float(c) for c in np.asarray(go.meshColor).reshape(-1)[:4]]
    return _material(ids, rgba)


def _primitive_geom(
    ids: _Ids, geom: Any
) -> tuple[dict[str, Any], NDArray[np.float64] | None] | None:
    """three.js geometry of a coal primitive and its intrinsic transform (None: not one)."""
    import coal

    if isinstance(geom, coal.Sphere):
        return _sphere_geom(ids, geom.radius), None
    if isinstance(geom, coal.Box):
        return _box_geom(ids, 2.0 * np.asarray(geom.halfSide)), None
    if isinstance(geom, coal.Cylinder):
        r = geom.radius
        return _cylinder_geom(ids, 2.0 * geom.halfLength, r, r), _Y_TO_Z
    if isinstance(geom, coal.Cone):
        return _cylinder_geom(ids, 2.0 * geom.halfLength, 0.0, geom.radius), _Y_TO_Z
    if isinstance(geom, coal.Capsule):
        v, f = capsule_mesh(geom.radius, 2.0 * geom.halfLength)
        return _buffer_geom(ids, v, f), None
    return None


def _geometry_object(ids: _Ids, style: ViewerStyle, go: Any) -> dict[str, Any] | None:
    """three.js JSON of one pinocchio GeometryObject (None if unsupported)."""
    import coal

    geom = go.geometry
    scale = np.diag([*np.asarray(go.meshScale, dtype=float).reshape(3), 1.0])
    mesh_path = str(getattr(go, "meshPath", "") or "")
    suffix = Path(mesh_path).suffix.lower()
    try:
        shape = _primitive_geom(ids, geom)
        if shape is None and style.meshes == "file" and suffix in _MESH_SUFFIXES:
            return _mesh_file_object(ids, style, go, mesh_path, suffix, scale)
        if shape is None and isinstance(geom, coal.BVHModelBase) and geom.num_vertices > 0:
            # coal's triangles already include the mesh scale.
            v = np.asarray(geom.vertices(), dtype=float).reshape(-1, 3)
            f = np.array([list(t) for t in _triangles(geom)], dtype=np.int64)
            shape = _buffer_geom(ids, v, f), None
        if shape is not None:
            return _mesh_object(ids, shape[0], _robot_material(ids, style, go), shape[1])
        if suffix in _MESH_SUFFIXES:
            return _mesh_file_object(ids, style, go, mesh_path, suffix, scale)
    except Exception as exc:  # a broken mesh must not stop the whole view
        warnings.warn(f"cannot draw geometry {go.name!r}: {exc}", stacklevel=3)
        return None
    warnings.warn(f"cannot draw geometry {go.name!r} of type {type(geom).__name__}", stacklevel=3)
    return None


def _mesh_file_object(
    ids: _Ids, style: ViewerStyle, go: Any, mesh_path: str, suffix: str, scale: NDArray[np.float64]
) -> dict[str, Any]:
    """A mesh file embedded as it is (a Collada file keeps its own materials if it may)."""
    import umsgpack

    own_materials = suffix == ".dae" and style.robot_color is None and not go.overrideMaterial
    if own_materials:
        # Like pinocchio's meshcat viewer: the Collada file with its own materials.
        with open(mesh_path, encoding="utf-8", errors="replace") as fh:
            text = fh.read()
        return {
            "metadata": {"version": 4.5, "type": "Object"},
            "geometries": [],
            "materials": [],
            "object": {
                "uuid": ids("obj"),
                "type": "_meshfile_object",
                "format": "dae",
                "data": text,
                "resources": {},
                "matrix": _col_major(scale),
            },
        }
    data: Any
    if suffix == ".stl":
        with open(mesh_path, "rb") as fb:
            data = umsgpack.Ext(0x12, fb.read())
    else:
        with open(mesh_path, encoding="utf-8", errors="replace") as fh:
            data = fh.read()
    g = {"uuid": ids("geom"), "type": "_meshfile_geometry", "format": suffix[1:], "data": data}
    return _mesh_object(ids, g, _robot_material(ids, style, go), scale)


def _obstacle_object(ids: _Ids, style: ViewerStyle, ob: ObstacleShape) -> dict[str, Any]:
    """three.js JSON of an obstacle's shape, centred at the origin."""
    mat = _material(ids, style.obstacle_color)
    if ob.shape == "sphere":
        return _mesh_object(ids, _sphere_geom(ids, float(ob.radius or 0.0)), mat)
    if ob.shape == "box":
        assert ob.size is not None
        return _mesh_object(ids, _box_geom(ids, ob.size), mat)
    r = float(ob.radius or 0.0)
    length = float(ob.length or 0.0)
    if ob.shape == "cylinder":
        g = _cylinder_geom(ids, max(length, 1e-4), r, r, 48)
        return _mesh_object(ids, g, mat, _Y_TO_Z)
    v, f = capsule_mesh(r, length)
    return _mesh_object(ids, _buffer_geom(ids, v, f), mat)
