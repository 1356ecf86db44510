"""The paper's control law, compiled (the production implementation of ``law = "paper"``).

Errors (eqs. 19-20, the sign of eq. 20 corrected):

    e = x - x_r,   dx_s = dx_r - Ks e,   s = dx - dx_s,   ddx_s = ddx_r - Ks (dx - dx_r)

Generalised forces (theta_d = 0), with tau_in the sum of the null-space terms' joint torques:

    F_x     = Lambda ddx_s + mu11 dx_s + mu12 theta - Kp s - f_hat
    F_theta = J_N^T tau_in - K_theta theta + mu21 dx
    tau     = g + J^T F_x + J_N#^T F_theta

Each term's share of the null-space torque, J_N#^T J_N^T tau_k, is reported too.

Inertia-scaled gains: a rate R_p > 0 packed after K_theta replaces Kp by R_p Lambda, a rate
R_theta > 0 replaces K_theta by R_theta Xi (both from the decomposition of this step), so that
s and theta decay at about R 1/s whatever the robot's inertia; a rate of 0 uses the matrix.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from vffnull.kernel.layout import decomposition_views, torque_offsets
from vffnull.kernel.linalg import mtv, mv

__all__ = ["paper_law", "paper_law_into", "paper_law_views"]


@njit(cache=True, error_model="numpy")
def paper_law(g, J, x, dec, task, tau_in, gains):
    """The packed torque of the paper's law: see :func:`paper_law_into`, whose arguments
    these are (but ``out``)."""
    out = np.empty(torque_offsets(g.shape[0], J.shape[0], tau_in.shape[0])[-1])
    paper_law_into(g, J, x, dec, task, tau_in, gains, out)
    return out


@njit(cache=True, error_model="numpy")
def paper_law_into(g, J, x, dec, task, tau_in, gains, out):
    """The torque of the paper's law into ``out`` (the module docstring's formulas).

    Args:
        g: Gravity torques [N m], (n,).
        J: Task Jacobian, (m, n).
        x: Task position [m], (m,).
        dec: The packed decomposition of :func:`vffnull.kernel.decompose`.
        task: Rows x_r [m], dx_r [m/s], ddx_r [m/s^2] and the measured external task force
            f_hat [N], (4, m).
        tau_in: The null-space terms' joint torques [N m], (k, n).
        gains: Ks [1/s] (m, m), Kp [kg/s] (m, m), K_theta (r, r), then the rates R_p and
            R_theta [1/s] (0: use Kp, K_theta; > 0: R_p Lambda, R_theta Xi), packed in this
            order, (2 m^2 + r^2 + 2,).

        out: Written with the packed torque (see :func:`vffnull.kernel.layout.torque_offsets`),
            with the leakage |J M^-1 tau_null| [m/s^2].
    """
    paper_law_views(g, J, x, decomposition_views(dec, g.shape[0], J.shape[0]), task, tau_in,
                    gains, out)  # fmt: skip


@njit(cache=True, error_model="numpy")
def paper_law_views(g, J, x, views, task, tau_in, gains, out):
    """:func:`paper_law_into`, reading the decomposition from ``views``, its parts as
    :func:`vffnull.kernel.layout.decomposition_views` returns them."""
    n = g.shape[0]
    m = J.shape[0]
    r = n - m
    k = tau_in.shape[0]
    J_N, _, Lambda, _, Xi, J_N_sharp, _, mu_e, theta, dx, JMinv, _ = views
    Ks = gains[: m * m].reshape((m, m))
    Kp = gains[m * m : 2 * m * m].reshape((m, m))
    K_theta = gains[2 * m * m : 2 * m * m + r * r].reshape((r, r))
    kp_rate = gains[2 * m * m + r * r]
    k_theta_rate = gains[2 * m * m + r * r + 1]
    o = torque_offsets(n, m, k)
    tau = out[o[0] : o[1]]
    tau_task = out[o[1] : o[2]]
    tau_null = out[o[2] : o[3]]
    tau_terms = out[o[3] : o[4]].reshape((k, n))
    e = out[o[4] : o[5]]
    s = out[o[5] : o[6]]
    F_x = out[o[6] : o[7]]
    F_theta = out[o[7] : o[8]]
    scalars = out[o[8] : o[9]]

    x_r, dx_r, ddx_r, f_hat = task[0], task[1], task[2], task[3]
    mu11 = mu_e[:m, :m]
    mu12 = mu_e[:m, m:]
    mu21 = mu_e[m:, :m]
    # errors: e = x - x_r, dx_s = dx_r - Ks e, s = dx - dx_s, ddx_s = ddx_r - Ks (dx - dx_r)
    dx_s = np.empty(m)
    ddx_s = np.empty(m)
    for i in range(m):
        e[i] = x[i] - x_r[i]
        ddx_s[i] = dx[i] - dx_r[i]
    mv(Ks, ddx_s, ddx_s, 0.0, -1.0)
    for i in range(m):
        ddx_s[i] += ddx_r[i]
        dx_s[i] = dx_r[i]
    mv(Ks, e, dx_s, 1.0, -1.0)
    for i in range(m):
        s[i] = dx[i] - dx_s[i]
    # F_x = Lambda ddx_s + mu11 dx_s + mu12 theta - Kp s - f_hat  (Kp = R_p Lambda if R_p > 0)
    for i in range(m):
        F_x[i] = -f_hat[i]
    mv(Lambda, ddx_s, F_x, 1.0)
    mv(mu11, dx_s, F_x, 1.0)
    mv(mu12, theta, F_x, 1.0)
    if kp_rate > 0.0:
        mv(Lambda, s, F_x, 1.0, -kp_rate)
    else:
        mv(Kp, s, F_x, 1.0, -1.0)
    # F_theta = J_N^T tau_in - K_theta theta + mu21 dx (K_theta = R_theta Xi if R_theta > 0),
    # each term's share J_N#^T J_N^T tau_k
    tau_sum = np.zeros(n)
    projected = np.empty(r)
    for j in range(k):
        for i in range(n):
            tau_sum[i] += tau_in[j, i]
        mtv(J_N, tau_in[j], projected)
        mtv(J_N_sharp, projected, tau_terms[j])
    mtv(J_N, tau_sum, F_theta)
    if k_theta_rate > 0.0:
        mv(Xi, theta, F_theta, 1.0, -k_theta_rate)
    else:
        mv(K_theta, theta, F_theta, 1.0, -1.0)
    mv(mu21, dx, F_theta, 1.0)
    # tau = g + J^T F_x + J_N#^T F_theta
    tau_task[:] = g
    mtv(J, F_x, tau_task, 1.0)
    mtv(J_N_sharp, F_theta, tau_null)
    for i in range(n):
        tau[i] = tau_task[i] + tau_null[i]
    # leakage |J M^-1 tau_null|
    leak = np.empty(m)
    mv(JMinv, tau_null, leak)
    total = 0.0
    for i in range(m):
        total += leak[i] * leak[i]
    scalars[0] = math.sqrt(total)
