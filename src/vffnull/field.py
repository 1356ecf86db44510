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
"""

from __future__ import annotations

import logging
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .errors import ScenarioError
from .obstacles import Obstacle
from .robot import Robot

__all__ = ["FieldParams", "FieldResult", "ForceField"]

_LOG = logging.getLogger(__name__)
_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
_GJK_TOLERANCE = 1e-9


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
        objects = robot.collision_model.geometryObjects
        for indices in groups.values():
            self._link_objects.append([gm.addGeometryObject(objects[k]) for k in indices])
            self._joint_of_link.append(int(objects[indices[0]].parentJoint))
        self._obstacle_objects = []
        for obs in self.obstacles:
            obj = pin.GeometryObject(
                f"obstacle:{obs.name}", 0, 0, pin.SE3.Identity(), obs.geometry()
            )
            self._obstacle_objects.append(gm.addGeometryObject(obj))
        self._pairs: dict[tuple[int, int], int] = {}
        for own in self._link_objects:
            for ko in self._obstacle_objects:
                for kl in own:
                    gm.addCollisionPair(pin.CollisionPair(kl, ko))
                    self._pairs[(kl, ko)] = len(self._pairs)
        self.geometry_model = gm
        self.geometry_data = pin.GeometryData(gm)
        for req in self.geometry_data.distanceRequests:
            req.gjk_tolerance = _GJK_TOLERANCE
        self._warned: set[tuple[int, int]] = set()

    @property
    def n_links(self) -> int:
        """L, the number of controlled links with collision geometry."""
        return len(self.link_names)

    def compute(
        self, data: pin.Data, obstacle_positions: np.ndarray, t: float = 0.0
    ) -> FieldResult:
        """Evaluate the field.

        Args:
            data: Pinocchio data of ``robot.model`` with the joint placements (``oMi``) and
                joint Jacobians (``J``) of the current configuration already computed
                (e.g. by ``computeJointJacobians``).
            obstacle_positions: Obstacle centres [m], (O, 3).
            t: Time [s], for warnings.
        """
        L, O, n = self.n_links, len(self.obstacles), self.model.nv
        gm, gd = self.geometry_model, self.geometry_data
        eta = np.full((L, O), np.inf)
        p_link = np.zeros((L, O, 3))
        p_obs = np.zeros((L, O, 3))
        normal = np.zeros((L, O, 3))
        force = np.zeros((L, O, 3))
        tau_e = np.zeros(n)
        if O:
            pin.updateGeometryPlacements(self.model, data, gm, gd)
            for o, ko in enumerate(self._obstacle_objects):
                gd.oMg[ko] = pin.SE3(np.eye(3), np.asarray(obstacle_positions[o], dtype=float))
            pin.computeDistances(gm, gd)
        results = gd.distanceResults
        for i, own in enumerate(self._link_objects):
            for o, ko in enumerate(self._obstacle_objects):
                best = None
                for kl in own:
                    res = results[self._pairs[(kl, ko)]]
                    if best is None or res.min_distance < best.min_distance:
                        best = res
                assert best is not None
                eta[i, o] = best.min_distance
                p_link[i, o] = best.getNearestPoint1()
                p_obs[i, o] = best.getNearestPoint2()
                normal[i, o] = -np.asarray(best.normal)
                magnitude = self.params.force_magnitude(eta[i, o])
                if magnitude == 0.0:
                    continue
                if eta[i, o] <= 0.0 and (i, o) not in self._warned:
                    self._warned.add((i, o))
                    _LOG.warning(
                        "t = %.3f s: link %s is in contact with obstacle %s (distance %.3g m); "
                        "the field's force is saturated at %.3g N",
                        t,
                        self.link_names[i],
                        self.obstacles[o].name,
                        eta[i, o],
                        magnitude,
                    )
                force[i, o] = magnitude * normal[i, o]
                tau_e += self.point_jacobian(data, i, p_link[i, o]).T @ force[i, o]
        clearance = eta.min(axis=1) if O else np.full(L, np.inf)
        return FieldResult(eta, p_link, p_obs, normal, force, tau_e, clearance)

    def point_jacobian(self, data: pin.Data, link: int, point: np.ndarray) -> np.ndarray:
        """Translational Jacobian (3, n) of a world point [m] fixed to link ``link``."""
        joint = self._joint_of_link[link]
        local = data.oMi[joint].actInv(np.asarray(point, dtype=float))
        J = pin.getFrameJacobian(self.model, data, joint, pin.SE3(np.eye(3), local), _LWA)
        return np.asarray(J[:3])

    def reset_warnings(self) -> None:
        """Forget which contacts were already reported."""
        self._warned.clear()
