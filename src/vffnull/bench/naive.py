"""The controller step written the straightforward way: the oracle of the tests and the
comparison of ``vffnull bench``.

:class:`NaiveController` computes the same torque as :class:`vffnull.control.Controller` (the
paper's law, corrected, with the same transported null-space basis, singularity damping,
impedance and force field), but the way the equations read, with plain numpy:
``np.linalg.inv`` and ``np.linalg.pinv``, every matrix of the decomposition formed in full
(J_e^-1, dJ_e, mu_e), nothing reused between the terms, every link-obstacle distance computed
each step.

This is a second statement of the decomposition and the law **on purpose**: the production
path is the compiled :func:`vffnull.kernel.decompose` and :func:`vffnull.kernel.paper_law`,
and this independent twin checks it (``tests/test_kernel.py`` and ``tests/test_bench.py``
compare every part to round-off) and is the yardstick of its speed. It shares no code with the
production path beyond Pinocchio, coal and the field's force magnitude.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from vffnull.control.gains import Gains
from vffnull.dynamics.singularity import SingularityPolicy
from vffnull.field import FieldParams, geometry_data
from vffnull.field.geometry import hull_object
from vffnull.model.robot import Robot
from vffnull.obstacles.obstacle import Obstacle

__all__ = ["NaiveController", "NaiveStep"]


class NaiveStep(NamedTuple):
    """The oracle's torque [N m] (n,) and the decomposition it computed on the way."""

    tau: np.ndarray
    J_N: np.ndarray
    dJ_N: np.ndarray
    Lambda: np.ndarray
    J_sharp: np.ndarray
    Xi: np.ndarray
    J_N_sharp: np.ndarray
    dJ_N_sharp: np.ndarray
    mu_e: np.ndarray
    theta: np.ndarray
    sigma_min: float
    damping2: float
    tau_e: np.ndarray


_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


class NaiveController:
    """The straightforward controller step (see the module docstring).

    Args:
        robot: The robot model.
        gains: The gains.
        q_rest: Stiffness reference configuration, (nq,).
        obstacles: The obstacles of the force field.
        params: The field's parameters.
        policy: Singularity handling.
    """

    def __init__(
        self,
        robot: Robot,
        gains: Gains,
        q_rest: np.ndarray,
        obstacles: Sequence[Obstacle] = (),
        params: FieldParams | None = None,
        policy: SingularityPolicy | None = None,
    ) -> None:
        self.robot = robot
        self.model = robot.model
        self.data = robot.model.createData()
        self.gains = gains
        self.q_rest = np.array(q_rest, dtype=float)
        self.params = params
        self.policy = policy or SingularityPolicy()
        self.rows = list(robot.task.rows)
        self.J_N: np.ndarray | None = None
        gm = pin.GeometryModel()
        self.links: list[tuple[int, list[int]]] = []
        objects = robot.collision_model.geometryObjects
        use_hulls = params is not None and params.meshes == "convex_hull"
        for indices in robot.link_geometries().values():
            ids = []
            for k in indices:
                hull = hull_object(objects[k]) if use_hulls else None
                ids.append(gm.addGeometryObject(hull if hull is not None else objects[k]))
            self.links.append((int(objects[indices[0]].parentJoint), ids))
        self.obstacle_ids = [
            gm.addGeometryObject(
                pin.GeometryObject(f"obstacle:{o.name}", 0, 0, pin.SE3.Identity(), o.geometry())
            )
            for o in obstacles
        ]
        self.pair_index: dict[tuple[int, int], int] = {}
        for _, ids in self.links:
            for ko in self.obstacle_ids:
                for kl in ids:
                    self.pair_index[(kl, ko)] = len(self.pair_index)
                    gm.addCollisionPair(pin.CollisionPair(kl, ko))
        self.gm = gm
        self.gd = geometry_data(gm)  # same solver settings as the field

    def field_torque(self, positions: np.ndarray) -> np.ndarray:
        """tau_e = sum_i J_i^T f_i over every link-obstacle pair (the kinematics must be set)."""
        model, data = self.model, self.data
        tau_e = np.zeros(model.nv)
        if self.params is None or not self.obstacle_ids:
            return tau_e
        pin.updateGeometryPlacements(model, data, self.gm, self.gd)
        for o, ko in enumerate(self.obstacle_ids):
            self.gd.oMg[ko] = pin.SE3(np.eye(3), np.asarray(positions[o], dtype=float))
        pin.computeDistances(self.gm, self.gd)
        for joint, ids in self.links:
            for ko in self.obstacle_ids:
                results = [self.gd.distanceResults[self.pair_index[(kl, ko)]] for kl in ids]
                best = min(results, key=lambda r: r.min_distance)
                magnitude = self.params.force_magnitude(best.min_distance)
                if magnitude == 0.0:
                    continue
                f = magnitude * -np.asarray(best.normal)
                local = data.oMi[joint].actInv(np.asarray(best.getNearestPoint1()))
                Jp = pin.getFrameJacobian(model, data, joint, pin.SE3(np.eye(3), local), _LWA)
                tau_e += Jp[:3].T @ f
        return tau_e

    def step(
        self,
        q: np.ndarray,
        v: np.ndarray,
        x_r: np.ndarray,
        dx_r: np.ndarray,
        ddx_r: np.ndarray,
        obstacle_positions: np.ndarray | None = None,
        f_hat: np.ndarray | None = None,
    ) -> NaiveStep:
        """The commanded torque [N m] at (q, v) and its decomposition; advances the basis."""
        model, data, gains = self.model, self.data, self.gains
        q = np.asarray(q, dtype=float)
        v = np.asarray(v, dtype=float)
        # per-step terms
        pin.computeJointJacobiansTimeVariation(model, data, q, v)
        pin.updateFramePlacement(model, data, self.robot.tip_id)
        M = pin.crba(model, data, q)
        M = np.triu(M) + np.triu(M, 1).T
        C = pin.computeCoriolisMatrix(model, data, q, v).copy()
        g = pin.computeGeneralizedGravity(model, data, q).copy()
        J = pin.getFrameJacobian(model, data, self.robot.tip_id, _LWA)[self.rows]
        dJ = pin.getFrameJacobianTimeVariation(model, data, self.robot.tip_id, _LWA)[self.rows]
        x = data.oMf[self.robot.tip_id].translation[self.rows]
        n, m = J.shape[1], J.shape[0]
        Minv = np.linalg.inv(M)
        # singularity damping
        sigma_min = float(np.linalg.svd(J, compute_uv=False)[-1])
        threshold, lam_max = self.policy.threshold, self.policy.damping
        lam2 = 0.0
        if sigma_min < threshold:
            lam2 = lam_max**2 * (1.0 - (sigma_min / threshold) ** 2)
        if lam2 == 0.0:
            J_pinv = np.linalg.pinv(J)
        else:
            J_pinv = J.T @ np.linalg.inv(J @ J.T + lam2 * np.eye(m))
        # transported null-space basis
        if self.J_N is None:
            self.J_N = np.linalg.svd(J)[2][m:].T
        A = (np.eye(n) - J_pinv @ J) @ self.J_N
        w, V = np.linalg.eigh(A.T @ A)
        J_N = A @ V @ np.diag(1.0 / np.sqrt(w)) @ V.T
        self.J_N = J_N
        dJ_N = -J_pinv @ dJ @ J_N
        # decomposition
        scale = np.trace(J @ Minv @ J.T) / np.trace(J @ J.T)
        Lambda = np.linalg.inv(J @ Minv @ J.T + lam2 * scale * np.eye(m))
        J_sharp = Minv @ J.T @ Lambda
        Xi = J_N.T @ M @ J_N
        J_N_sharp = np.linalg.inv(Xi) @ J_N.T @ M
        dM = C + C.T
        dXi = dJ_N.T @ M @ J_N + J_N.T @ dM @ J_N + J_N.T @ M @ dJ_N
        dJ_N_sharp = np.linalg.inv(Xi) @ (dJ_N.T @ M + J_N.T @ dM - dXi @ J_N_sharp)
        J_e_inv = np.hstack((J_sharp, J_N))
        dJ_e = np.vstack((dJ, dJ_N_sharp))
        mu_e = J_e_inv.T @ (C - M @ J_e_inv @ dJ_e) @ J_e_inv
        mu11, mu12, mu21 = mu_e[:m, :m], mu_e[:m, m:], mu_e[m:, :m]
        theta = J_N_sharp @ v
        # field
        tau_e = self.field_torque(
            np.zeros((0, 3)) if obstacle_positions is None else obstacle_positions
        )
        # control law
        dx = J @ v
        e = x - x_r
        dx_s = dx_r - gains.Ks @ e
        s = dx - dx_s
        ddx_s = ddx_r - gains.Ks @ (dx - dx_r)
        F_x = Lambda @ ddx_s + mu11 @ dx_s - gains.Kp @ s + mu12 @ theta
        if f_hat is not None:
            F_x = F_x - f_hat
        q_err = pin.difference(model, self.q_rest, q)
        F_theta = -gains.K_theta @ theta - J_N.T @ gains.Kv @ q_err + J_N.T @ tau_e + mu21 @ dx
        tau = np.asarray(g + J.T @ F_x + J_N_sharp.T @ F_theta)
        return NaiveStep(
            tau, J_N, dJ_N, Lambda, J_sharp, Xi, J_N_sharp, dJ_N_sharp, mu_e, theta,
            sigma_min, lam2, tau_e,
        )  # fmt: skip
