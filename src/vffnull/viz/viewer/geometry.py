"""The primitive objects vffnull adds to the scene, as meshcat geometries.

Obstacles, the reference marker and the field's segments and arrows are ``meshcat.geometry``
spheres, boxes and cylinders (with the number of sides each needs) and Pinocchio's capsule
mesh (``createCapsule``, the one its viewer draws coal capsules with), lowered through
:func:`vffnull.viz.viewer.recorder._lowered`.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from vffnull.viz.viewer.commands import _import_meshcat
from vffnull.viz.viewer.recorder import _Ids as _Ids  # the objects' uuids (tests import it here)

__all__: list[str] = []


# three.js cylinders run along y; ours along z.
_Y_TO_Z = np.array([[1.0, 0, 0, 0], [0, 0, -1.0, 0], [0, 1.0, 0, 0], [0, 0, 0, 1.0]])


def _sphere_geom(r: float) -> Any:
    _import_meshcat()
    import meshcat.geometry as mg

    return mg.Sphere(float(r))


def _box_geom(size: ArrayLike) -> Any:
    _import_meshcat()
    import meshcat.geometry as mg

    return mg.Box([float(v) for v in np.asarray(size, dtype=float).reshape(3)])


def _cylinder_geom(height: float, r_top: float, r_bottom: float, segments: int = 32) -> Any:
    """A three.js cylinder (axis y, ``r_top`` at +y) with ``segments`` sides."""
    _import_meshcat()
    import meshcat.geometry as mg

    geom = mg.Cylinder(float(height), radiusTop=float(r_top), radiusBottom=float(r_bottom))
    geom.radialSegments = int(segments)
    return geom


def _capsule_geom(radius: float, length: float) -> Any:
    """A capsule along z, centred at the origin (``length`` between the caps' centres [m])."""
    _import_meshcat()
    from pinocchio.visualize.meshcat_visualizer import createCapsule

    return createCapsule(float(length), float(radius))
