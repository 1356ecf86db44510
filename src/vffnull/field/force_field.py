"""The force field (:class:`ForceField`): per-step distances, forces and the torque tau_e.

Mesh distances whose convex-hull lower bound is beyond eta0 are deferred to the
:class:`~vffnull.field.result.FieldResult` (see :mod:`vffnull.field`).
"""

from __future__ import annotations

import logging
import math
from collections.abc import Sequence
from typing import Any

import coal
import numpy as np
import pinocchio as pin

from ..kernel import wrench_torque
from ..obstacles import Obstacle
from ..robot import Robot
from .geometry import _convex_hull, geometry_data
from .params import FieldParams
from .result import FieldResult

__all__ = ["ForceField"]

# the package's logger name (contact warnings are reported as "vffnull.field")
_LOG = logging.getLogger("vffnull.field")
_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
# a hull distance above eta0 + this margin [m] proves the mesh distance is beyond eta0
_HULL_MARGIN = 1e-6


class ForceField:
    """Distances, forces and torques between the controlled links and the obstacles.

    Args:
        robot: The robot; the collision objects of its controlled links are used.
        obstacles: The obstacles.
        params: The field's parameters.
    """

    def __init__(self, robot: Robot, obstacles: Sequence[Obstacle], params: FieldParams) -> None:
        self.robot = robot
        self.model = robot.model
        self.params = params
        self.obstacles = tuple(obstacles)
        groups = robot.link_geometries()
        self.link_names: tuple[str, ...] = tuple(groups)
        gm = pin.GeometryModel()
        self._link_objects: list[list[int]] = []
        self._joint_of_link: list[int] = []
        hulls: dict[int, int] = {}
        objects = robot.collision_model.geometryObjects
        for indices in groups.values():
            own = []
            for k in indices:
                obj = objects[k]
                kl = gm.addGeometryObject(obj)
                own.append(kl)
                if isinstance(obj.geometry, coal.BVHModelBase):
                    hull = _convex_hull(obj.geometry)
                    if hull is not None:
                        hobj = pin.GeometryObject(
                            f"{obj.name}:hull",
                            obj.parentJoint,
                            obj.parentFrame,
                            obj.placement,
                            hull,
                        )
                        hulls[kl] = gm.addGeometryObject(hobj)
            self._link_objects.append(own)
            self._joint_of_link.append(int(objects[indices[0]].parentJoint))
        self._obstacle_objects = []
        for obs in self.obstacles:
            obj = pin.GeometryObject(
                f"obstacle:{obs.name}", 0, 0, pin.SE3.Identity(), obs.geometry()
            )
            self._obstacle_objects.append(gm.addGeometryObject(obj))
        self._pairs: dict[tuple[int, int], int] = {}

        def pair(a: int, b: int) -> int:
            gm.addCollisionPair(pin.CollisionPair(a, b))
            self._pairs[(a, b)] = len(self._pairs)
            return self._pairs[(a, b)]

        # per (link, obstacle): [(exact pair, hull pair or -1), ...] over the link's objects
        self._plan: list[list[list[tuple[int, int]]]] = []
        for own in self._link_objects:
            per_obstacle = []
            for ko in self._obstacle_objects:
                per_obstacle.append(
                    [(pair(kl, ko), pair(hulls[kl], ko) if kl in hulls else -1) for kl in own]
                )
            self._plan.append(per_obstacle)
        self.geometry_model = gm
        self.geometry_data = geometry_data(gm)
        # the result of each pair, read in place after each query (the vector is not resized)
        self._results = [self.geometry_data.distanceResults[k] for k in range(len(self._pairs))]
        self._lazy_data = self.model.createData()
        self._lazy_geometry = geometry_data(gm)
        # one computeDistances call covers the cheap pairs: primitives and hulls; a mesh's own
        # pair is queried alone, when its hull does not prove it beyond eta0
        for per_obstacle in self._plan:
            for plan in per_obstacle:
                for exact, hull in plan:
                    if hull >= 0:
                        self.geometry_data.deactivateCollisionPair(exact)
        self._cheap_pairs = tuple(
            k for k in range(len(self._pairs)) if self.geometry_data.activeCollisionPairs[k]
        )
        # support masks: joint velocity indices that move each link (world-frame Jacobian)
        n = self.model.nv
        self._support_t = np.zeros((max(self.n_links, 1), n))
        for i, joint in enumerate(self._joint_of_link):
            for j in self.model.supports[joint]:
                if j > 0:
                    jm = self.model.joints[j]
                    self._support_t[i, jm.idx_v : jm.idx_v + jm.nv] = 1.0
        self._warned: set[tuple[int, int]] = set()
        self.last_pairs: tuple[int, ...] = ()
        """The coal pairs (indices in ``geometry_model.collisionPairs``) of the last compute."""

    @property
    def n_links(self) -> int:
        """L, the number of controlled links with collision geometry."""
        return len(self.link_names)

    def _place_obstacles(self, gd: pin.GeometryData, positions: np.ndarray) -> None:
        oMg = gd.oMg
        for o, ko in enumerate(self._obstacle_objects):
            oMg[ko].translation = positions[o]  # rotation stays the identity

    def compute(
        self,
        data: pin.Data,
        obstacle_positions: np.ndarray,
        t: float = 0.0,
        q: np.ndarray | None = None,
    ) -> FieldResult:
        """Evaluate the field.

        Args:
            data: Pinocchio data of ``robot.model`` with the joint placements (``oMi``) and
                joint Jacobians (``J``) of the current configuration already computed
                (e.g. by ``computeJointJacobians``).
            obstacle_positions: Obstacle centres [m], (O, 3).
            t: Time [s], for warnings.
            q: The configuration of ``data``, (nq,). Given, the distances that the force does
                not need are deferred until read (see :mod:`vffnull.field`); None: every
                distance is computed now.
        """
        O = len(self._obstacle_objects)
        pairs: dict[tuple[int, int], tuple[Any, ...]] = {}
        pending: dict[tuple[int, int], float] = {}
        if not O:
            self.last_pairs = ()
            result = FieldResult._lazy(
                self, np.zeros(self.model.nv), pairs, pending, None, np.zeros((0, 3))
            )
            result._materialise()
            return result
        gm, gd = self.geometry_model, self.geometry_data
        params = self.params
        eta0 = params.eta0
        positions = np.array(obstacle_positions, dtype=float).reshape(O, 3)
        pin.updateGeometryPlacements(self.model, data, gm, gd)
        self._place_obstacles(gd, positions)
        pin.computeDistances(gm, gd)
        used = list(self._cheap_pairs)
        results = self._results
        defer = q is not None
        enabled = params.enabled
        wrench: list[float] | None = None
        exact_pending: set[tuple[int, int]] = set()
        for i, per_obstacle in enumerate(self._plan):
            for o, plan in enumerate(per_obstacle):
                best = None
                best_d = math.inf
                bound = math.inf
                for exact, hull in plan:
                    if hull >= 0:
                        if defer:
                            h = results[hull].min_distance - _HULL_MARGIN
                            if h > eta0:
                                if h < bound:
                                    bound = h
                                continue
                        pin.computeDistance(gm, gd, exact)
                        used.append(exact)
                    res = results[exact]
                    d = res.min_distance
                    if best is None or d < best_d:
                        best, best_d = res, d
                if best is None or ((best_d > eta0 or not enabled) and (defer or bound < math.inf)):
                    # no force: its witness points and normal are read only if asked for
                    if bound < best_d:
                        pending[(i, o)] = bound
                    else:
                        pending[(i, o)] = best_d
                        exact_pending.add((i, o))
                    continue
                n0, n1, n2 = best.normal.tolist()
                nrm = (-n0, -n1, -n2)
                p1 = best.getNearestPoint1()
                if best_d > eta0 or not enabled:
                    pairs[(i, o)] = (best_d, p1, best.getNearestPoint2(), nrm, 0.0)
                    continue
                magnitude = params.force_magnitude(best_d)
                pairs[(i, o)] = (best_d, p1, best.getNearestPoint2(), nrm, magnitude)
                if best_d <= 0.0 and (i, o) not in self._warned:
                    self._warn(t, i, o, best_d, magnitude)
                f0, f1, f2 = -magnitude * n0, -magnitude * n1, -magnitude * n2
                x, y, z = p1.tolist()
                if wrench is None:
                    wrench = [0.0] * (6 * self.n_links)
                k = 6 * i
                wrench[k] += f0
                wrench[k + 1] += f1
                wrench[k + 2] += f2
                wrench[k + 3] += y * f2 - z * f1
                wrench[k + 4] += z * f0 - x * f2
                wrench[k + 5] += x * f1 - y * f0
        if wrench is not None:
            # tau_e = sum_i (J_w^T w_i) restricted to the joints that move link i, w_i the sum
            # of link i's wrenches [f; p x f] (compiled: vffnull.kernel.wrench_torque)
            tau_e = np.zeros(self.model.nv)
            wrench_torque(data.J, self._support_t, np.array(wrench), tau_e)
        else:
            tau_e = np.zeros(self.model.nv)
        self.last_pairs = tuple(used)
        qq = None if q is None else np.array(q, dtype=float)
        result = FieldResult._lazy(self, tau_e, pairs, pending, qq, positions, exact_pending)
        if q is None:
            result._materialise()
        return result

    def _warn(self, t: float, i: int, o: int, eta: float, magnitude: float) -> None:
        self._warned.add((i, o))
        _LOG.warning(
            "t = %.3f s: link %s is in contact with obstacle %s (distance %.3g m); "
            "the field's force is saturated at %.3g N",
            t,
            self.link_names[i],
            self.obstacles[o].name,
            eta,
            magnitude,
        )

    def _deferred(
        self, q: np.ndarray, positions: np.ndarray, keys: Sequence[tuple[int, int]]
    ) -> dict[tuple[int, int], tuple[Any, ...]]:
        """Exact distances of the pairs ``keys`` at configuration q (the field's own data)."""
        model, data = self.model, self._lazy_data
        gm, gd = self.geometry_model, self._lazy_geometry
        pin.forwardKinematics(model, data, q)
        pin.updateGeometryPlacements(model, data, gm, gd)
        self._place_obstacles(gd, positions)
        out: dict[tuple[int, int], tuple[Any, ...]] = {}
        # (this GeometryData keeps every pair active: only computeDistance is called on it)
        for i, o in keys:
            best = None
            for exact, _ in self._plan[i][o]:
                pin.computeDistance(gm, gd, exact)
                res = gd.distanceResults[exact]
                if best is None or res.min_distance < best.min_distance:
                    best = res
            assert best is not None
            d = best.min_distance
            magnitude = self.params.force_magnitude(d)
            assert magnitude == 0.0, "a deferred pair must be beyond eta0"
            out[(i, o)] = (
                d,
                best.getNearestPoint1(),
                best.getNearestPoint2(),
                tuple(-x for x in best.normal.tolist()),
                0.0,
            )
        return out

    def point_jacobian(self, data: pin.Data, link: int, point: np.ndarray) -> np.ndarray:
        """Translational Jacobian (3, n) of a world point [m] fixed to link ``link``."""
        joint = self._joint_of_link[link]
        local = data.oMi[joint].actInv(np.asarray(point, dtype=float))
        J = pin.getFrameJacobian(self.model, data, joint, pin.SE3(np.eye(3), local), _LWA)
        return np.asarray(J[:3])

    def reset_warnings(self) -> None:
        """Forget which contacts were already reported."""
        self._warned.clear()
