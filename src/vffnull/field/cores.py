"""Exact mesh distances to spheres and capsules through their cores (:class:`MeshDistances`).

A sphere is a point swept by a ball of radius r, a capsule a segment swept by one: the distance
from a link's mesh to such an obstacle is the mesh's distance to the obstacle's *core* (the
centre, the axis segment; a coal shape of radius 0) less r, with the same witness point on the
mesh and the same normal; the obstacle's witness point is the core's moved by r along the
normal towards the mesh.

Why: coal's mesh-shape distance prunes the mesh's bounding volumes (OBBRSS) by their distance
to the shape's own bounding volume, which for a ball is loose by about its radius, so it visits
every triangle in a shell that thick. On Kinova's meshes (1,500 to 44,600 triangles), a sphere
of 4 cm at 0.1-0.4 m took 40 us to 5 ms a query; its centre, 25 times less time in all, with
the same distance within 3e-16 m and the same witness points and normal within 2e-15
(capsules alike). Boxes and cylinders have no such core: they are queried as they are.

The identity holds while the core is farther than r from the mesh; a core found within r (plus
:data:`CORE_MARGIN`) of the mesh, where the shapes touch or penetrate, is queried again with the
obstacle itself, so contact and penetration are coal's own results.
"""

from __future__ import annotations

from collections.abc import Mapping, MutableSequence, Sequence
from typing import NamedTuple

import coal
import numpy as np
import pinocchio as pin

__all__ = ["CORE_MARGIN", "CorePair", "MeshDistances", "add_cores", "obstacle_core"]

CORE_MARGIN = 1e-6
"""Below this distance [m] of the obstacle through its core, the obstacle itself is queried."""


class CorePair(NamedTuple):
    """A mesh pair queried through an obstacle's core.

    Attributes:
        pair: The coal pair of the mesh and the obstacle itself (the fallback).
        radius: The obstacle's radius [m], the core's distance less the obstacle's.
    """

    pair: int
    radius: float


def obstacle_core(shape: coal.ShapeBase) -> tuple[coal.ShapeBase, float] | None:
    """The core of a sphere (its centre) or a capsule (its axis), and the radius swept over it.

    Returns:
        (the core, a coal shape of radius 0 in the obstacle's frame, the radius [m]), or None
        for other shapes and for a radius of 0 (the shape is its own core).
    """
    if isinstance(shape, coal.Sphere) and shape.radius > 0.0:
        return coal.Sphere(0.0), float(shape.radius)
    if isinstance(shape, coal.Capsule) and shape.radius > 0.0:
        return coal.Capsule(0.0, 2.0 * float(shape.halfLength)), float(shape.radius)
    return None


def add_cores(
    geometry_model: pin.GeometryModel,
    obstacle_objects: Sequence[int],
    plan: Sequence[MutableSequence[tuple[int, int]]],
    enabled: bool = True,
) -> tuple[list[tuple[int, int]], dict[int, CorePair]]:
    """Add the cores of the spheres and capsules to a field's GeometryModel, and their pairs.

    Args:
        geometry_model: The field's GeometryModel, with its pairs; the cores' objects
            (``"<obstacle>:core"``) and pairs are appended.
        obstacle_objects: The obstacles' objects in it, (O,).
        plan: Each group's ``[(exact pair, hull pair or -1), ...]``; an entry with a hull
            whose exact pair is with a sphere or a capsule gets the pair of its mesh and the
            core instead (in place).
        enabled: False adds nothing (the obstacles themselves are queried).

    Returns:
        The objects placed at each obstacle's position, (obstacle o, object): the obstacles'
        (in order) then the cores'; and the core pairs, each with its obstacle pair and radius.
    """
    gm = geometry_model
    placed = list(enumerate(obstacle_objects))
    cores: dict[int, tuple[int, float]] = {}  # obstacle object: (its core's object, radius)
    for o, ko in enumerate(obstacle_objects):
        core = obstacle_core(gm.geometryObjects[ko].geometry) if enabled else None
        if core is not None:
            name = f"{gm.geometryObjects[ko].name}:core"
            kc = gm.addGeometryObject(pin.GeometryObject(name, 0, 0, pin.SE3.Identity(), core[0]))
            cores[ko] = (kc, core[1])
            placed.append((o, kc))
    pairs: dict[int, CorePair] = {}
    for entries in plan:
        for j, (exact, hull) in enumerate(entries):
            kl, ko = gm.collisionPairs[exact].first, gm.collisionPairs[exact].second
            if hull >= 0 and ko in cores:
                kc, radius = cores[ko]
                gm.addCollisionPair(pin.CollisionPair(kl, kc))
                entries[j] = (len(gm.collisionPairs) - 1, hull)
                pairs[entries[j][0]] = CorePair(exact, radius)
    return placed, pairs


class MeshDistances:
    """Exact distances of mesh pairs on one GeometryData, through the cores where there are.

    Args:
        geometry_model: The GeometryModel of the pairs.
        geometry_data: Its GeometryData, whose distance results hold the queries' results.
        cores: For each core pair (a mesh and an obstacle's core), the obstacle's own pair
            and radius; pairs not in it are queried as they are.
    """

    def __init__(
        self,
        geometry_model: pin.GeometryModel,
        geometry_data: pin.GeometryData,
        cores: Mapping[int, CorePair],
    ) -> None:
        self._gm = geometry_model
        self._gd = geometry_data
        self._cores = dict(cores)
        self._results = [
            geometry_data.distanceResults[k] for k in range(len(geometry_model.collisionPairs))
        ]
        # core pairs whose last query fell back to the obstacle itself: their own pair
        self._fallback: dict[int, int] = {}

    def distance(self, pair: int, queried: list[int] | None = None) -> float:
        """Query pair ``pair`` and return its exact distance [m] (negative in penetration).

        A core pair is the obstacle's distance through its core, or the obstacle's own pair
        queried when the shapes are within :data:`CORE_MARGIN`; either way that distance is
        left in the pair's ``min_distance`` (its witness points are :meth:`witnesses`'). The
        coal pairs queried are appended to ``queried``.
        """
        gm, gd, results = self._gm, self._gd, self._results
        pin.computeDistance(gm, gd, pair)
        if queried is not None:
            queried.append(pair)
        core = self._cores.get(pair)
        if core is None:
            return float(results[pair].min_distance)
        res = results[pair]
        d = res.min_distance - core.radius
        if d > CORE_MARGIN:
            self._fallback.pop(pair, None)
        else:
            self._fallback[pair] = core.pair
            pin.computeDistance(gm, gd, core.pair)
            if queried is not None:
                queried.append(core.pair)
            d = results[core.pair].min_distance
        res.min_distance = d  # (the pair's result holds the obstacle's distance, as others)
        return float(d)

    def witnesses(self, pair: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The last query's witness points [m] (on the link, on the obstacle, world frame) and
        coal's unit normal (from the link towards the obstacle) of pair ``pair``, (3,) each,
        new arrays."""
        core = self._cores.get(pair)
        if core is None:
            res = self._results[pair]
            return res.getNearestPoint1(), res.getNearestPoint2(), np.array(res.normal)
        own = self._fallback.get(pair)
        if own is not None:
            res = self._results[own]
            return res.getNearestPoint1(), res.getNearestPoint2(), np.array(res.normal)
        res = self._results[pair]
        normal = np.array(res.normal)
        return res.getNearestPoint1(), res.getNearestPoint2() - core.radius * normal, normal
