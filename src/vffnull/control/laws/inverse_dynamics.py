"""The inverse-dynamics variant of the control law (``controller.law = "inverse_dynamics"``).

Compute the joint acceleration that gives the desired task and null-space accelerations, and
command it through the full model:

    ddx_des    = ddx_s - Lambda^-1 Kp s
    dtheta_des = Xi^-1 (-K_theta theta + J_N^T tau_in)
    a          = J# (ddx_des - dJ v) + J_N (dtheta_des - d(J_N#)/dt v)
    tau        = M a + nle - J^T f_hat

so that, with the plant M dv + nle = tau + J^T f,

    task:  Lambda ds/dt + Kp s = f - f_hat
    null:  Xi dtheta/dt + K_theta theta = J_N^T tau_in

The task loop is the paper's without mu11; the null-space loop loses the coupling mu22 (the
natural Coriolis terms of the null-space motion are cancelled instead of kept), which changes
the null-space impedance. The null-space terms still cannot accelerate the tip: J a does not
depend on dtheta_des. Written with numpy (a variant, not the speed-critical default);
``tau_task`` = M a_task + nle - J^T f_hat, ``tau_null`` = M a_null, ``F_x`` holds ddx_des
[m/s^2] and ``F_theta`` dtheta_des. Inertia-scaled gains (:class:`~vffnull.control.Rate`) are
honoured as in the paper's law: Kp = R Lambda(q), K_theta = R Xi(q) at every step (then
Lambda^-1 Kp s = R s and Xi^-1 K_theta theta = R theta).
"""

from __future__ import annotations

import numpy as np

from vffnull.control.gains import Gains
from vffnull.control.torque import ControlTorque
from vffnull.dynamics import Decomposition, Terms

__all__ = ["InverseDynamicsLaw"]


class InverseDynamicsLaw:
    """The inverse-dynamics law (module docstring); see :class:`~vffnull.control.laws.base.Law`."""

    name = "inverse_dynamics"

    @np.errstate(over="ignore", invalid="ignore")
    def torque(
        self,
        terms: Terms,
        dec: Decomposition,
        task: np.ndarray,
        tau_in: np.ndarray,
        gains: Gains,
        term_names: tuple[str, ...],
    ) -> ControlTorque:
        """The torque of one step (see :meth:`vffnull.control.laws.base.Law.torque`); an
        overflow gives a non-finite torque, which the controller reports (no numpy warning)."""
        x_r, dx_r, ddx_r, f_hat = task
        v, J, M = terms.v, terms.J, terms.M
        dx = J @ v
        e = terms.x - x_r
        s = dx - (dx_r - gains.Ks @ e)
        ddx_s = ddx_r - gains.Ks @ (dx - dx_r)
        ddx_des = ddx_s - np.linalg.solve(dec.Lambda, gains.Kp_at(dec) @ s)
        J_N, Xi = dec.J_N, dec.Xi
        projected = tau_in @ J_N  # (k, r): J_N^T tau_k for each term
        dtheta_des = np.linalg.solve(Xi, projected.sum(axis=0) - gains.K_theta_at(dec) @ dec.theta)
        a_task = dec.J_sharp @ (ddx_des - terms.dJ @ v)
        a_null = J_N @ (dtheta_des - dec.dJ_N_sharp @ v)
        tau_task = M @ a_task + terms.nle - J.T @ f_hat
        tau_terms = (M @ J_N @ np.linalg.solve(Xi, projected.T)).T.reshape(tau_in.shape)
        tau_null = M @ a_null
        return ControlTorque.from_parts(
            tau_task=tau_task,
            tau_null=tau_null,
            tau_terms=tau_terms,
            e=e,
            s=s,
            F_x=ddx_des,
            F_theta=dtheta_des,
            leakage=float(np.linalg.norm(dec.JMinv @ tau_null)),
            term_names=term_names,
        )
