"""The virtual repulsive force field on the links (the paper's eqs. 27-29, corrected).

For every pair of a controlled link i and an obstacle, coal gives the distance eta_i between
the link's collision geometry and the obstacle (surface to surface), the link's witness point
p_i and the unit normal n_i pointing from the obstacle to the link (grad eta_i). Then

    U_i   = 1/2 gamma (1/eta_i - 1/eta0)^2            eta_min < eta_i <= eta0   (27)
    f_i   = gamma (1/eta_i - 1/eta0) / eta_i^2 n_i    = -dU_i/dp_i              (28, corrected)
    f_i   = f_max n_i                                  eta_i <= eta_min (saturated)
    tau_e = + sum_i J_i^T f_i                          (29, sign corrected)

with J_i the translational Jacobian of the point p_i on link i. The paper's eq. (28) drops the
1/eta^2 factor (``exact_gradient=False`` reproduces the printed law), and its (29) carries a
minus sign that would pull the links into the obstacle. f_max defaults to the force at eta_min,
so the field is continuous there.

How the distances are computed (exactly, and only as far as needed):

- Every pair is a link's collision object and an obstacle; coal computes its distance
  (``pin.computeDistance`` on the field's own GeometryModel).
- A mesh (BVH) object costs 10-30 us a distance; a primitive about 1 us. Each mesh object also
  gets its convex hull, which contains it, so the hull's distance (about 1.5 us) is a lower
  bound of the mesh's. When that bound exceeds eta0 (less a 1e-6 m margin for GJK's tolerance)
  the pair's force is exactly zero and its mesh distance is *deferred*: it is not needed by the
  law. A link's pair is resolved when its exact distance is at most eta0 or when none of its
  objects is deferred. A pair without force (beyond eta0, or a disabled field) keeps only its
  distance (exact, or the bound) at the step; its witness points and normal are read later.
- Deferred distances are still exact wherever they are read: the first access to ``eta``,
  ``clearance``, the witness points, normals or forces of a :class:`FieldResult` computes them
  at the configuration of that step (forward kinematics on the field's own data). The
  simulator's minimum-clearance metric uses :meth:`FieldResult.link_clearance` only for links
  whose lower bound is below the running minimum, so it stays exact as well.
- Deferral needs the configuration: ``compute(..., q=q)`` (the controller passes it). Without
  ``q`` everything is computed at once.
- coal's GJK starts every query from its default guess, not from the one cached by the previous
  query (Pinocchio's default), so that a distance depends only on the current placements and
  not on which queries ran before (with the cached guess, results differed at the solver's
  tolerance from one history to another).
- tau_e = sum_i J_i^T f_i is evaluated as J_w^T [f_i; p_i x f_i] with the world-frame joint
  Jacobian ``data.J`` restricted to the joints that move link i (the same product as the point
  Jacobian's, without building it); the wrenches of a link are summed first, and the products
  are one compiled call (:func:`vffnull.kernel.wrench_torque`).
"""

from __future__ import annotations

import logging
import math
import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import coal
import numpy as np
import pinocchio as pin

from .errors import ScenarioError
from .kernel import wrench_torque
from .obstacles import Obstacle
from .robot import Robot

__all__ = ["FieldParams", "FieldResult", "ForceField"]

_LOG = logging.getLogger(__name__)
_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
_GJK_TOLERANCE = 1e-9
# a hull distance above eta0 + this margin [m] proves the mesh distance is beyond eta0
_HULL_MARGIN = 1e-6
_RESULT_FIELDS = ("eta", "witness_link", "witness_obstacle", "normal", "force", "clearance")


@dataclass(frozen=True)
class FieldParams:
    """Parameters of the force field.

    Attributes:
        gamma: Intensity gamma [N m^2] (exact gradient) or [N m] (printed law).
        eta0: Range eta0 [m]: no force beyond it.
        eta_min: Saturation distance [m]: the force is f_max below it.
        f_max: Saturated force [N]; None: the force at eta_min (continuous field).
        enabled: False: distances are still computed (for the clearance) but no force acts.
        exact_gradient: True: f = -grad U; False: the paper's printed eq. (28).
    """

    gamma: float
    eta0: float
    eta_min: float
    f_max: float | None = None
    enabled: bool = True
    exact_gradient: bool = True

    def __post_init__(self) -> None:
        if not self.gamma >= 0:
            raise ScenarioError(f"field.gamma must be >= 0, got {self.gamma}")
        if not 0 < self.eta_min < self.eta0:
            raise ScenarioError(
                f"field: need 0 < eta_min < eta0, got eta_min={self.eta_min}, eta0={self.eta0}"
            )
        if self.f_max is not None and not self.f_max > 0:
            raise ScenarioError(f"field.f_max must be > 0, got {self.f_max}")

    def _unsaturated(self, eta: float) -> float:
        gain = self.gamma * (1.0 / eta - 1.0 / self.eta0)
        return gain / eta**2 if self.exact_gradient else gain

    @property
    def saturation(self) -> float:
        """The force magnitude below eta_min [N]."""
        return self.f_max if self.f_max is not None else self._unsaturated(self.eta_min)

    def force_magnitude(self, eta: float) -> float:
        """|f| [N] at distance eta [m] (eq. 28 corrected, saturated below eta_min)."""
        if not self.enabled or eta > self.eta0:
            return 0.0
        if eta <= self.eta_min:
            return self.saturation
        return self._unsaturated(eta)

    def potential(self, eta: float) -> float:
        """U [J] at distance eta [m] for eta > eta_min (eq. 27)."""
        if eta > self.eta0:
            return 0.0
        return 0.5 * self.gamma * (1.0 / eta - 1.0 / self.eta0) ** 2


@dataclass(frozen=True)
class FieldResult:
    """The field at one step; L links, O obstacles, n joints.

    Only ``tau_e`` is computed by the step itself; the other arrays are filled on first access
    (exactly: deferred distances are computed then, see the module docstring).

    Attributes:
        eta: Distances [m], (L, O) (negative in penetration).
        witness_link: Witness points on the links [m], (L, O, 3).
        witness_obstacle: Witness points on the obstacles [m], (L, O, 3).
        normal: Unit normals from the obstacle to the link, (L, O, 3).
        force: Forces on the links [N], (L, O, 3).
        tau_e: The field's joint torque [N m], (n,).
        clearance: Distance of each link to its nearest obstacle [m], (L,) (inf if O = 0).
    """

    eta: np.ndarray
    witness_link: np.ndarray
    witness_obstacle: np.ndarray
    normal: np.ndarray
    force: np.ndarray
    tau_e: np.ndarray
    clearance: np.ndarray

    @classmethod
    def _lazy(
        cls,
        field: ForceField,
        tau_e: np.ndarray,
        pairs: dict[tuple[int, int], tuple[Any, ...]],
        pending: dict[tuple[int, int], float],
        q: np.ndarray | None,
        positions: np.ndarray,
        exact: set[tuple[int, int]] | None = None,
    ) -> FieldResult:
        """A result whose arrays are built on first access (see :meth:`__getattr__`).

        ``exact``: the pending pairs whose value in ``pending`` is their exact distance
        (computed at the step, only the witness points were not read).
        """
        self = object.__new__(cls)
        d = self.__dict__
        d["tau_e"] = tau_e
        d["_field"] = field
        d["_pairs"] = pairs
        d["_pending"] = pending
        d["_exact"] = exact if exact is not None else set()
        # per link: the smallest value over its pairs (exact unless a pair has only a bound)
        low = [math.inf] * field.n_links
        inexact: set[int] = set()
        for (i, _), value in pending.items():
            if value < low[i]:
                low[i] = value
        for (i, _), rec in pairs.items():
            if rec[0] < low[i]:
                low[i] = rec[0]
        for key in pending:
            if key not in d["_exact"]:
                inexact.add(key[0])
        d["_low"] = low
        d["_inexact"] = inexact
        d["_q"] = q
        d["_positions"] = positions
        return self

    def __getattr__(self, name: str) -> Any:
        # only called for attributes not yet in __dict__: the lazily built arrays
        if name in _RESULT_FIELDS and "_field" in self.__dict__:
            self._materialise()
            return self.__dict__[name]
        raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")

    def _resolve(self, keys: Sequence[tuple[int, int]]) -> None:
        """Compute the exact distances of deferred pairs ``keys``."""
        d = self.__dict__
        todo = [k for k in keys if k in d["_pending"]]
        if todo:
            d["_pairs"].update(d["_field"]._deferred(d["_q"], d["_positions"], todo))
            for k in todo:
                del d["_pending"][k]

    def _materialise(self) -> None:
        d = self.__dict__
        field: ForceField = d["_field"]
        self._resolve(list(d["_pending"]))
        L, O = field.n_links, len(field.obstacles)
        eta = np.full((L, O), np.inf)
        p_link = np.zeros((L, O, 3))
        p_obs = np.zeros((L, O, 3))
        normal = np.zeros((L, O, 3))
        force = np.zeros((L, O, 3))
        for (i, o), (dist, p1, p2, nrm, mag) in d["_pairs"].items():
            eta[i, o] = dist
            p_link[i, o] = p1
            p_obs[i, o] = p2
            normal[i, o] = nrm
            if mag != 0.0:
                force[i, o] = mag * np.asarray(nrm)
        d["eta"] = eta
        d["witness_link"] = p_link
        d["witness_obstacle"] = p_obs
        d["normal"] = normal
        d["force"] = force
        d["clearance"] = eta.min(axis=1) if O else np.full(L, np.inf)
        for key in (
            "_field",
            "_pairs",
            "_pending",
            "_exact",
            "_low",
            "_inexact",
            "_q",
            "_positions",
        ):
            del d[key]

    def clearance_lower_bound(self) -> np.ndarray:
        """A lower bound of ``clearance`` [m], (L,), exact for links with no deferred pair."""
        d = self.__dict__
        if "_field" not in d:
            return np.asarray(d["clearance"])
        return np.array(d["_low"])

    def link_clearance(self, link: int) -> float:
        """The exact clearance [m] of one link (computing only its deferred pairs)."""
        d = self.__dict__
        if "_field" not in d:
            return float(d["clearance"][link])
        if link not in d["_inexact"]:
            return float(d["_low"][link])
        field: ForceField = d["_field"]
        keys = [(link, o) for o in range(len(field.obstacles))]
        pending, exact = d["_pending"], d["_exact"]
        # a pending pair whose distance was computed at the step needs no new query
        self._resolve([k for k in keys if k in pending and k not in exact])
        values = [rec[0] for (i, _), rec in d["_pairs"].items() if i == link]
        values += [pending[k] for k in keys if k in pending]
        return float(min(values)) if values else math.inf

    @property
    def active(self) -> np.ndarray:
        """Pairs with a non-zero force, (L, O) bool."""
        return np.any(self.force != 0.0, axis=2)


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
                not need are deferred until read (see the module docstring); None: every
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
