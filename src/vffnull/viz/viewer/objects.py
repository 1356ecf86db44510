"""The obstacles as three.js objects (the robot is Pinocchio's: see :mod:`.recorder`)."""

from __future__ import annotations

from typing import Any

from vffnull.errors import ScenarioError, StateError
from vffnull.obstacles.shapes import SHAPES, SIZE_KEYS, VIEWER_KINDS
from vffnull.viz.viewer.data import ObstacleShape
from vffnull.viz.viewer.geometry import (
    _Y_TO_Z,
    _box_geom,
    _capsule_geom,
    _cylinder_geom,
    _sphere_geom,
)
from vffnull.viz.viewer.recorder import _Ids, _lowered, _mesh
from vffnull.viz.viewer.style import ViewerStyle

__all__: list[str] = []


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
    kind = geometry.get("kind")
    color = style.obstacle_rgba(ob.color)
    if kind == "sphere":
        return _lowered(ids, _mesh(_sphere_geom(float(geometry["radius"])), color))
    if kind == "box":
        return _lowered(ids, _mesh(_box_geom(geometry["size"]), color))
    if kind == "cylinder":  # three.js: axis y, radiusTop at +y; turned so that y is world z
        g = _cylinder_geom(
            float(geometry["height"]),
            float(geometry["radius_top"]),
            float(geometry["radius_bottom"]),
            48,
        )
        return _lowered(ids, _mesh(g, color), _Y_TO_Z)
    if kind == "capsule":
        g = _capsule_geom(float(geometry["radius"]), float(geometry["length"]))
        return _lowered(ids, _mesh(g, color))
    raise StateError(
        f"obstacle {ob.name!r}: the viewer cannot draw the geometry kind {kind!r} of shape "
        f"{ob.shape!r}; it draws {', '.join(VIEWER_KINDS)}"
    )
