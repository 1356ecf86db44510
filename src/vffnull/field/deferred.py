"""The distances a field step deferred, computed when a result is read (:class:`DeferredQueries`).

A step defers a mesh's distance when its convex hull's distance, a lower bound, is beyond eta0,
and the witness points of every pair without force. :class:`DeferredQueries` computes them
later, at the step's configuration and obstacle positions, on Pinocchio and coal data of its
own: it reads nothing the field's next steps overwrite, so a result gives the same numbers
whenever it is read. A deferred mesh found within eta0 after all (its hull's bound failed)
is reported once, and its hull is never used as a bound again (:data:`DISTRUSTED_HULL`).
"""

from __future__ import annotations

import logging
import math
from collections.abc import Mapping, MutableSequence, Sequence

import numpy as np
import pinocchio as pin

from vffnull.field.cores import CorePair, MeshDistances
from vffnull.field.geometry import geometry_data
from vffnull.field.pairs import PairRecords

__all__ = ["DISTRUSTED_HULL", "DeferredQueries"]

_LOG = logging.getLogger("vffnull.field")

DISTRUSTED_HULL = -2
"""The hull pair of a plan entry whose hull's bound failed once: its mesh is queried exactly
at every step from then on (-1 is a mesh without hull)."""


class DeferredQueries:
    """Exact distances, witness points and normals of pairs after their step
    (a :class:`~vffnull.field.pairs.PairQueries`).

    Args:
        model: The robot's Pinocchio model.
        geometry_model: The field's GeometryModel (links' objects, hulls, obstacles).
        plan: For each pair g, its coal pairs ``[(exact pair, hull pair or -1), ...]`` (an
            exact pair may be a core pair, see :mod:`~vffnull.field.cores`),
            shared with the field: an entry whose hull bound fails is set to
            ``(exact pair, DISTRUSTED_HULL)``, and the field then queries that mesh exactly.
        placed_objects: The objects placed at each obstacle's position: (obstacle o, object
            index in ``geometry_model``), the obstacles' and their cores'.
        cores: The plan's pairs queried through an obstacle's core (see
            :class:`~vffnull.field.cores.MeshDistances`).
        link_names: The links' names, (L,) (for warnings).
        obstacle_names: The obstacles' names, (O,) (for warnings).
        eta0: The field's range [m] (for the warning on pairs found within it).
        enabled: Whether the field acts (a disabled field warns of nothing).
    """

    def __init__(
        self,
        model: pin.Model,
        geometry_model: pin.GeometryModel,
        plan: Sequence[MutableSequence[tuple[int, int]]],
        placed_objects: Sequence[tuple[int, int]],
        cores: Mapping[int, CorePair],
        link_names: Sequence[str],
        obstacle_names: Sequence[str],
        eta0: float,
        enabled: bool,
    ) -> None:
        self._model = model
        self._data = model.createData()
        self._gm = geometry_model
        # (this GeometryData keeps every pair active: only computeDistance is called on it)
        self._gd = geometry_data(geometry_model)
        self._plan = plan
        self._placements = [(o, self._gd.oMg[k]) for o, k in placed_objects]
        self._meshes = MeshDistances(geometry_model, self._gd, cores)
        self._link_names = tuple(link_names)
        self._obstacle_names = tuple(obstacle_names)
        self._eta0 = float(eta0)
        self._enabled = bool(enabled)
        self._warned: set[int] = set()

    def query(
        self, q: np.ndarray, positions: np.ndarray, t: float, groups: Sequence[int]
    ) -> PairRecords:
        """The exact distances, witness points and normals of pairs ``groups``.

        Computed at configuration q, (nq,), and obstacle positions [m], (O, 3), by forward
        kinematics on this object's own data; t [s] is the step's time, for messages. The
        magnitudes are zero: the step applied no force to these pairs. The records are the
        caller's own (new lists). A pair that the step
        bounded beyond eta0 but turns out to be within it (its mesh was not inside its convex
        hull) is reported by a warning, once per mesh and obstacle: the step's torque was
        computed without it, and from then on the field queries that mesh exactly (its hull
        is distrusted): a bound that failed once is never used again.
        """
        gm, gd, data, meshes = self._gm, self._gd, self._data, self._meshes
        pin.forwardKinematics(self._model, data, q)
        pin.updateGeometryPlacements(self._model, data, gm, gd)
        for o, placement in self._placements:
            placement.translation = positions[o]  # rotation stays the identity
        eta: list[float] = []
        p_link: list[np.ndarray] = []
        p_obs: list[np.ndarray] = []
        normal: list[tuple[float, ...]] = []
        for g in groups:
            best_d, best_pair = math.inf, -1
            for exact, _ in self._plan[g]:
                d = meshes.distance(exact)
                if best_pair < 0 or d < best_d:
                    best_d, best_pair = d, exact
            if best_pair < 0:
                raise ValueError(f"pair {g} has no collision objects")
            # (with the field enabled, a queried pair within eta0 can only be one that the
            # step bounded beyond eta0: the step read every pair known to be within it)
            if best_d <= self._eta0 and self._enabled:
                self._warn_inside(t, g, best_pair, best_d)
            eta.append(best_d)
            link_point, obstacle_point, n = meshes.witnesses(best_pair)  # (fresh arrays)
            p_link.append(link_point)
            p_obs.append(obstacle_point)
            # coal's normal points from the link to the obstacle
            normal.append(tuple(-x for x in n.tolist()))
        return PairRecords(list(groups), eta, p_link, p_obs, normal, [0.0] * len(eta))

    def reset_warnings(self) -> None:
        """Forget which pairs were already reported."""
        self._warned.clear()

    def _warn_inside(self, t: float, g: int, pair: int, eta: float) -> None:
        plan = self._plan[g]
        for j, (exact, hull) in enumerate(plan):
            if exact == pair and hull >= 0:
                plan[j] = (exact, DISTRUSTED_HULL)
        if pair in self._warned:
            return
        self._warned.add(pair)
        O = len(self._obstacle_names)
        mesh = self._gm.geometryObjects[self._gm.collisionPairs[pair].first].name
        _LOG.warning(
            "t = %.3f s: link %s: mesh %s is %.3g m from obstacle %s, within eta0 = %.3g m, "
            "although its convex hull's distance put it beyond eta0; the field's torque at "
            "that step was computed without this pair (its force is reported as zero); its "
            "mesh distance is computed exactly from now on",
            t,
            self._link_names[g // O],
            mesh,
            eta,
            self._obstacle_names[g % O],
            self._eta0,
        )
