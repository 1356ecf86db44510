"""The plant: Pinocchio's forward dynamics (ABA), integrated with RK4 on the configuration
manifold.

One step of length h from (q, v) with the torque held constant:

    k_i = (v_i, a_i),  a_i = aba(q_i, v_i, tau + J_tip(q_i)^T f(t_i))
    q_2 = integrate(q, h/2 v_1),  q_3 = integrate(q, h/2 v_2),  q_4 = integrate(q, h v_3)
    q'  = integrate(q, h (v_1 + 2 v_2 + 2 v_3 + v_4) / 6)
    v'  = v + h (a_1 + 2 a_2 + 2 a_3 + a_4) / 6

The stages are taken in the tangent space at q (``pin.integrate``), so continuous joints stay
on the unit circle. Each stage's increments and the final weighted sums are one compiled call
each (:func:`vffnull.kernel.rk4_stage`, :func:`vffnull.kernel.rk4_combine`: numpy's operations
in numpy's order).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pinocchio as pin

from vffnull.kernel import rk4_combine, rk4_stage
from vffnull.model.robot import Robot

__all__ = ["Plant"]

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


class Plant:
    """The simulated robot (its own Pinocchio data, separate from the controller's).

    Args:
        robot: The robot model.
        force: External tip force [N] in the world frame as a function of time, or None.
    """

    def __init__(self, robot: Robot, force: Callable[[float], np.ndarray] | None = None) -> None:
        self.model = robot.model
        self.data = robot.model.createData()
        self.tip_id = robot.tip_id
        self.force = force
        # dq and the stage velocities v_2, v_3, v_4 of step(), reused (the results are new arrays)
        self._scratch = tuple(np.empty(robot.nv) for _ in range(4))

    def acceleration(self, t: float, q: np.ndarray, v: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """dv/dt [rad/s^2 or m/s^2] under torque tau [N m] and the external force at time t."""
        if self.force is not None:
            f = self.force(t)
            if np.any(f):
                J = pin.computeFrameJacobian(self.model, self.data, q, self.tip_id, _LWA)
                tau = tau + J[:3].T @ f
        # (pin.aba returns a fresh array: no copy needed)
        a: np.ndarray = pin.aba(self.model, self.data, q, v, tau)
        return a

    def step(
        self, t: float, q: np.ndarray, v: np.ndarray, tau: np.ndarray, h: float
    ) -> tuple[np.ndarray, np.ndarray]:
        """One RK4 step of length h [s]; returns (q, v) at t + h (new arrays)."""
        model, integrate, accel = self.model, pin.integrate, self.acceleration
        dq, v2, v3, v4 = self._scratch
        half = 0.5 * h
        a1 = accel(t, q, v, tau)
        rk4_stage(v, v, a1, half, dq, v2)
        a2 = accel(t + half, integrate(model, q, dq), v2, tau)
        rk4_stage(v, v2, a2, half, dq, v3)
        a3 = accel(t + half, integrate(model, q, dq), v3, tau)
        rk4_stage(v, v3, a3, h, dq, v4)
        a4 = accel(t + h, integrate(model, q, dq), v4, tau)
        v_next = np.empty_like(v)
        rk4_combine(v, v2, v3, v4, a1, a2, a3, a4, h, dq, v_next)
        return np.asarray(integrate(model, q, dq)), v_next
