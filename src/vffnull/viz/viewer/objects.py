"""The robot's pinocchio geometry objects and the obstacles as three.js objects."""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from vffnull.errors import ScenarioError, StateError
from vffnull.obstacles.shapes import SHAPES, SIZE_KEYS, VIEWER_KINDS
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
    """three.js JSON of an obstacle's shape, centred at the origin.

    The shape registry (:data:`vffnull.obstacles.shapes.SHAPES`) gives the obstacle's viewer
    geometry as plain data (a kind and its dimensions); this function draws each kind.

    Raises:
        StateError: An unknown shape, invalid sizes, or a viewer kind it cannot draw.
    """
    entry = SHAPES.get(ob.shape)
    if entry is None:
        raise StateError(f"obstacle {ob.name!r}: unknown shape {ob.shape!r}")
    try:
        sizes = entry.sizes_of({key: getattr(ob, key) for key in SIZE_KEYS})
    except ScenarioError as exc:
        raise StateError(f"obstacle {ob.name!r}: {exc}") from None
    geometry = entry.viewer_geometry(sizes)
    mat = _material(ids, style.obstacle_color)
    kind = geometry.get("kind")
    if kind == "sphere":
        return _mesh_object(ids, _sphere_geom(ids, float(geometry["radius"])), mat)
    if kind == "box":
        return _mesh_object(ids, _box_geom(ids, geometry["size"]), mat)
    if kind == "cylinder":  # three.js: axis y, radiusTop at +y; turned so that y is world z
        g = _cylinder_geom(
            ids,
            float(geometry["height"]),
            float(geometry["radius_top"]),
            float(geometry["radius_bottom"]),
            48,
        )
        return _mesh_object(ids, g, mat, _Y_TO_Z)
    if kind == "capsule":
        v, f = capsule_mesh(float(geometry["radius"]), float(geometry["length"]))
        return _mesh_object(ids, _buffer_geom(ids, v, f), mat)
    raise StateError(
        f"obstacle {ob.name!r}: the viewer cannot draw the geometry kind {kind!r} of shape "
        f"{ob.shape!r}; it draws {', '.join(VIEWER_KINDS)}"
    )
