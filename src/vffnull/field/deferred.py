"""The distances a field step deferred, computed when a result is read (:class:`DeferredQueries`).

A step defers a mesh's distance when its convex hull's distance, a lower bound, is beyond eta0,
and the witness points of every pair without force. :class:`DeferredQueries` computes them
later, at the step's configuration and obstacle positions, on Pinocchio and coal data of its
own: it reads nothing the field's next steps overwrite, so a result gives the same numbers
whenever it is read.
"""

from __future__ import annotations

import logging
from collections.abc import Sequence

import numpy as np
import pinocchio as pin

from vffnull.field.geometry import geometry_data
from vffnull.field.law import force_magnitude
from vffnull.field.pairs import PairRecords

__all__ = ["DeferredQueries"]

_LOG = logging.getLogger("vffnull.field")


def _frozen(a: np.ndarray) -> np.ndarray:
    a.setflags(write=False)
    return a


class DeferredQueries:
    """Exact distances, witness points and normals of pairs after their step
    (a :class:`~vffnull.field.pairs.PairQueries`).

    Args:
        model: The robot's Pinocchio model.
        geometry_model: The field's GeometryModel (links' objects, hulls, obstacles).
        plan: For each pair g, its coal pairs ``[(exact pair, hull pair or -1), ...]``.
        obstacle_objects: The obstacles' geometry objects in ``geometry_model``, (O,).
        link_names: The links' names, (L,) (for warnings).
        obstacle_names: The obstacles' names, (O,) (for warnings).
        constants: The force law's constants (:func:`vffnull.field.law.law_constants`).
    """

    def __init__(
        self,
        model: pin.Model,
        geometry_model: pin.GeometryModel,
        plan: Sequence[Sequence[tuple[int, int]]],
        obstacle_objects: Sequence[int],
        link_names: Sequence[str],
        obstacle_names: Sequence[str],
        constants: np.ndarray,
    ) -> None:
        self._model = model
        self._data = model.createData()
        self._gm = geometry_model
        # (this GeometryData keeps every pair active: only computeDistance is called on it)
        self._gd = geometry_data(geometry_model)
        self._plan = plan
        self._placements = [self._gd.oMg[k] for k in obstacle_objects]
        self._link_names = tuple(link_names)
        self._obstacle_names = tuple(obstacle_names)
        self._constants = constants
        self._warned: set[int] = set()

    def query(
        self, q: np.ndarray, positions: np.ndarray, t: float, groups: Sequence[int]
    ) -> PairRecords:
        """The exact distances, witness points and normals of pairs ``groups``.

        Computed at configuration q, (nq,), and obstacle positions [m], (O, 3), by forward
        kinematics on this object's own data; t [s] is the step's time, for messages. The
        magnitudes are zero: the step applied no force to these pairs. A pair that the step
        bounded beyond eta0 but turns out to be within it (its mesh was not inside its convex
        hull) is reported by a warning, once per mesh and obstacle: the step's torque was
        computed without it.
        """
        gm, gd, data = self._gm, self._gd, self._data
        pin.forwardKinematics(self._model, data, q)
        pin.updateGeometryPlacements(self._model, data, gm, gd)
        for placement, position in zip(self._placements, positions, strict=True):
            placement.translation = position  # rotation stays the identity
        k = len(groups)
        eta = np.empty(k)
        p_link, p_obs, normal = np.empty((k, 3)), np.empty((k, 3)), np.empty((k, 3))
        for j, g in enumerate(groups):
            best, best_pair = None, -1
            for exact, _ in self._plan[g]:
                pin.computeDistance(gm, gd, exact)
                res = gd.distanceResults[exact]
                if best is None or res.min_distance < best.min_distance:
                    best, best_pair = res, exact
            if best is None:
                raise ValueError(f"pair {g} has no collision objects")
            d = best.min_distance
            if force_magnitude(d, self._constants) != 0.0:
                self._warn_inside(t, g, best_pair, d)
            eta[j] = d
            p_link[j] = best.getNearestPoint1()
            p_obs[j] = best.getNearestPoint2()
            normal[j] = best.normal
        np.negative(normal, out=normal)  # coal's normal points from the link to the obstacle
        return PairRecords(
            _frozen(np.array(groups, dtype=np.int64)),
            _frozen(eta),
            _frozen(p_link),
            _frozen(p_obs),
            _frozen(normal),
            _frozen(np.zeros(k)),
        )

    def reset_warnings(self) -> None:
        """Forget which pairs were already reported."""
        self._warned.clear()

    def _warn_inside(self, t: float, g: int, pair: int, eta: float) -> None:
        if pair in self._warned:
            return
        self._warned.add(pair)
        O = len(self._obstacle_names)
        mesh = self._gm.geometryObjects[self._gm.collisionPairs[pair].first].name
        _LOG.warning(
            "t = %.3f s: link %s: mesh %s is %.3g m from obstacle %s, within eta0 = %.3g m, "
            "although its convex hull's distance put it beyond eta0; the field's torque at "
            "that step was computed without this pair (its force is reported as zero)",
            t,
            self._link_names[g // O],
            mesh,
            eta,
            self._obstacle_names[g % O],
            self._constants[1],
        )
