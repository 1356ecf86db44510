"""The compiled step (:func:`step_kernel`): decomposition and control law of a regular step."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from vffnull.kernel.layout import STATUS_FAILED, STATUS_OK, STATUS_SINGULAR
from vffnull.kernel.polar import _polar
from vffnull.kernel.spd import _cholesky, _cholesky_solve, _sigma_min, _spd_inv

__all__ = ["step_kernel"]


@njit(cache=True, error_model="numpy")
def step_kernel(
    M,
    Minv,
    C,
    g,
    J6,
    dJ6,
    tip,
    rows,
    v,
    J_N_prev,
    x_r,
    dx_r,
    ddx_r,
    q_err,
    tau_e,
    f_hat,
    Ks,
    Kp,
    K_theta,
    Kv,
    threshold,
    out,
):
    """The decomposition and the control law of one regular step (see :mod:`vffnull.kernel`).

    Writes the buffer ``out`` (see :func:`layout`) and returns a status: ``STATUS_OK``;
    ``STATUS_SINGULAR`` (sigma_min < threshold: only J, dJ, x, nle and sigma_min are written);
    ``STATUS_FAILED`` (a factorisation failed).
    """
    n = M.shape[0]
    m = rows.shape[0]
    r = n - m
    # buffer views (same order as layout())
    k = 0
    tau = out[k : k + n]
    k += n
    tau_task = out[k : k + n]
    k += n
    tau_null = out[k : k + n]
    k += n
    tau_field = out[k : k + n]
    k += n
    e = out[k : k + m]
    k += m
    s = out[k : k + m]
    k += m
    F_x = out[k : k + m]
    k += m
    F_theta = out[k : k + r]
    k += r
    J_N = out[k : k + n * r].reshape((n, r))
    k += n * r
    dJ_N = out[k : k + n * r].reshape((n, r))
    k += n * r
    Lambda = out[k : k + m * m].reshape((m, m))
    k += m * m
    J_sharp = out[k : k + n * m].reshape((n, m))
    k += n * m
    Xi = out[k : k + r * r].reshape((r, r))
    k += r * r
    J_N_sharp = out[k : k + r * n].reshape((r, n))
    k += r * n
    theta = out[k : k + r]
    k += r
    J = out[k : k + m * n].reshape((m, n))
    k += m * n
    dJ = out[k : k + m * n].reshape((m, n))
    k += m * n
    x = out[k : k + m]
    k += m
    nle = out[k : k + n]
    k += n
    scalars = out[k : k + 2]

    for i in range(m):
        row = rows[i]
        x[i] = tip[row]
        for j in range(n):
            J[i, j] = J6[row, j]
            dJ[i, j] = dJ6[row, j]
    for i in range(n):
        t = g[i]
        for j in range(n):
            t += C[i, j] * v[j]
        nle[i] = t
    JJt = np.empty((m, m))
    for i in range(m):
        for j in range(m):
            t = 0.0
            for c in range(n):
                t += J[i, c] * J[j, c]
            JJt[i, j] = t
    sigma = _sigma_min(J, JJt)
    scalars[0] = sigma
    scalars[1] = 0.0
    if not sigma >= threshold:
        return STATUS_SINGULAR

    # null-space basis: J_pinv = J^T (J J^T)^-1, A = J_N' - J_pinv (J J_N'), J_N = polar(A)
    W = np.empty((m, m))
    if not _spd_inv(JJt, W):
        return STATUS_FAILED
    J_pinv = np.empty((n, m))
    for i in range(n):
        for j in range(m):
            t = 0.0
            for c in range(m):
                t += J[c, i] * W[c, j]
            J_pinv[i, j] = t
    P = np.empty((m, r))  # J J_N'
    for i in range(m):
        for j in range(r):
            t = 0.0
            for c in range(n):
                t += J[i, c] * J_N_prev[c, j]
            P[i, j] = t
    A = np.empty((n, r))
    for i in range(n):
        for j in range(r):
            t = 0.0
            for c in range(m):
                t += J_pinv[i, c] * P[c, j]
            A[i, j] = J_N_prev[i, j] - t
    if not _polar(A, J_N):
        return STATUS_FAILED
    for i in range(m):  # dJ J_N
        for j in range(r):
            t = 0.0
            for c in range(n):
                t += dJ[i, c] * J_N[c, j]
            P[i, j] = t
    for i in range(n):
        for j in range(r):
            t = 0.0
            for c in range(m):
                t += J_pinv[i, c] * P[c, j]
            dJ_N[i, j] = -t

    # task inertia and J#
    JMinv = np.empty((m, n))
    for i in range(m):
        for j in range(n):
            t = 0.0
            for c in range(n):
                t += J[i, c] * Minv[c, j]
            JMinv[i, j] = t
    Li = np.empty((m, m))
    for i in range(m):
        for j in range(m):
            t = 0.0
            for c in range(n):
                t += JMinv[i, c] * J[j, c]
            Li[i, j] = t
    if not _spd_inv(Li, Lambda):
        return STATUS_FAILED
    for i in range(n):
        for j in range(m):
            t = 0.0
            for c in range(m):
                t += JMinv[c, i] * Lambda[c, j]
            J_sharp[i, j] = t
    # null-space inertia and J_N# = Xi^-1 (M J_N)^T
    MJ_N = np.empty((n, r))
    for i in range(n):
        for j in range(r):
            t = 0.0
            for c in range(n):
                t += M[i, c] * J_N[c, j]
            MJ_N[i, j] = t
    for i in range(r):
        for j in range(r):
            t = 0.0
            for c in range(n):
                t += J_N[c, i] * MJ_N[c, j]
            Xi[i, j] = t
    Lc = np.zeros((r, r))
    if not _cholesky(Xi, Lc):
        return STATUS_FAILED
    _cholesky_solve(Lc, MJ_N.T, J_N_sharp)
    for i in range(r):
        t = 0.0
        for c in range(n):
            t += J_N_sharp[i, c] * v[c]
        theta[i] = t

    # control law
    dx = np.empty(m)
    for i in range(m):
        t = 0.0
        for c in range(n):
            t += J[i, c] * v[c]
        dx[i] = t
    dx_s = np.empty(m)
    ddx_s = np.empty(m)
    for i in range(m):
        e[i] = x[i] - x_r[i]
    for i in range(m):
        t1 = 0.0
        t2 = 0.0
        for c in range(m):
            t1 += Ks[i, c] * e[c]
            t2 += Ks[i, c] * (dx[c] - dx_r[c])
        dx_s[i] = dx_r[i] - t1
        ddx_s[i] = ddx_r[i] - t2
        s[i] = dx[i] - dx_s[i]
    # u = J# dx_s + J_N theta; C^T J# (n, m)
    u = np.empty(n)
    for i in range(n):
        t = 0.0
        for c in range(m):
            t += J_sharp[i, c] * dx_s[c]
        for c in range(r):
            t += J_N[i, c] * theta[c]
        u[i] = t
    CtJs = np.empty((n, m))
    for i in range(n):
        for j in range(m):
            t = 0.0
            for c in range(n):
                t += C[c, i] * J_sharp[c, j]
            CtJs[i, j] = t
    dJu = np.empty(m)
    for i in range(m):
        t = 0.0
        for c in range(n):
            t += dJ[i, c] * u[c]
        dJu[i] = t
    for i in range(m):
        t = 0.0
        for c in range(m):
            t += Lambda[i, c] * ddx_s[c] - Kp[i, c] * s[c] - Lambda[i, c] * dJu[c]
        for c in range(n):
            t += CtJs[c, i] * u[c]
        F_x[i] = t - f_hat[i]
    # F_theta = J_N^T tau_e - J_N^T Kv q_err - K_theta theta + mu21 dx,
    # mu21 dx = -(dJ_N^T J^T Lambda dx + J_N^T C^T J# dx)
    Ldx = np.empty(m)
    for i in range(m):
        t = 0.0
        for c in range(m):
            t += Lambda[i, c] * dx[c]
        Ldx[i] = t
    y = np.empty(n)
    z = np.empty(n)
    kq = np.empty(n)
    for i in range(n):
        t = 0.0
        for c in range(m):
            t += J[c, i] * Ldx[c]
        y[i] = t
        t = 0.0
        for c in range(m):
            t += CtJs[i, c] * dx[c]
        z[i] = t
        t = 0.0
        for c in range(n):
            t += Kv[i, c] * q_err[c]
        kq[i] = t
    JNte = np.empty(r)
    for i in range(r):
        a = 0.0
        b = 0.0
        cpl = 0.0
        for c in range(n):
            a += J_N[c, i] * tau_e[c]
            b += J_N[c, i] * kq[c]
            cpl += dJ_N[c, i] * y[c] + J_N[c, i] * z[c]
        kt = 0.0
        for c in range(r):
            kt += K_theta[i, c] * theta[c]
        JNte[i] = a
        F_theta[i] = a - b - kt - cpl
    for i in range(n):
        t = g[i]
        for c in range(m):
            t += J[c, i] * F_x[c]
        tau_task[i] = t
        t1 = 0.0
        t2 = 0.0
        for c in range(r):
            t1 += J_N_sharp[c, i] * F_theta[c]
            t2 += J_N_sharp[c, i] * JNte[c]
        tau_null[i] = t1
        tau_field[i] = t2
        tau[i] = tau_task[i] + t1
    leak = 0.0
    for i in range(m):
        t = 0.0
        for c in range(n):
            t += JMinv[i, c] * tau_null[c]
        leak += t * t
    scalars[1] = math.sqrt(leak)
    return STATUS_OK
