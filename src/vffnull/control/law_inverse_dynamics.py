"""The inverse-dynamics variant of the control law (``controller.law = "inverse_dynamics"``).

The design note allows it beside the paper's law: compute the joint acceleration that gives the
desired task and null-space accelerations, and command it through the full model,

    ddx_des    = ddx_s - Lambda^-1 Kp s
    dtheta_des = Xi^-1 (-K_theta theta - J_N^T Kv q_err + J_N^T tau_e)
    a          = J_e^-1 ([ddx_des; dtheta_des] - dJ_e v)
    tau        = M a + nle - J^T f_hat

so that, with the plant M dv + nle = tau + J^T f,

    task:  Lambda ds/dt + Kp s = f - f_hat
    null:  Xi dtheta/dt + K_theta theta + J_N^T Kv q_err = J_N^T tau_e

The task loop is the paper's without mu11; the null-space loop loses the coupling mu22 (the
natural Coriolis terms of the null-space motion are cancelled instead of kept), which changes
the null-space impedance. The field's torque still cannot accelerate the tip: J a does not
depend on dtheta_des.
"""

from __future__ import annotations

import numpy as np

from vffnull.control.law_paper import ControlTorque, Gains, compute_sliding_errors
from vffnull.dynamics.decomposition import Decomposition
from vffnull.dynamics.terms import Terms

__all__ = ["compute_torque_inverse_dynamics"]


def compute_torque_inverse_dynamics(
    terms: Terms,
    dec: Decomposition,
    gains: Gains,
    x_r: np.ndarray,
    dx_r: np.ndarray,
    ddx_r: np.ndarray,
    q_err: np.ndarray,
    tau_e: np.ndarray,
    f_hat: np.ndarray | None = None,
) -> ControlTorque:
    """The inverse-dynamics law of the module docstring (theta_d = 0).

    Args and returns as :func:`vffnull.control.law_paper.compute_torque`; here ``F_x`` and
    ``F_theta`` hold the desired task acceleration [m/s^2] and null-space acceleration.
    """
    v = terms.v
    _, e, _, s, ddx_s = compute_sliding_errors(terms, gains, x_r, dx_r, ddx_r)
    ddx_des = ddx_s - np.linalg.solve(dec.Lambda, gains.Kp @ s)
    JN_t_tau_e = dec.J_N.T @ tau_e
    rhs = -gains.K_theta @ dec.theta - dec.J_N.T @ (gains.Kv @ q_err) + JN_t_tau_e
    dtheta_des = np.linalg.solve(dec.Xi, rhs)
    a_task = dec.J_sharp @ (ddx_des - dec.dJ_e[: dec.m] @ v)
    a_null = dec.J_N @ (dtheta_des - dec.dJ_e[dec.m :] @ v)
    tau_task = terms.M @ a_task + terms.nle
    if f_hat is not None:
        tau_task = tau_task - terms.J.T @ f_hat
    tau_null = terms.M @ a_null
    tau_field = terms.M @ (dec.J_N @ np.linalg.solve(dec.Xi, JN_t_tau_e))
    return ControlTorque(
        tau=tau_task + tau_null,
        tau_task=tau_task,
        tau_null=tau_null,
        tau_field=tau_field,
        e=e,
        s=s,
        F_x=ddx_des,
        F_theta=dtheta_des,
    )
