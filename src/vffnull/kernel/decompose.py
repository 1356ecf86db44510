"""The task / null-space decomposition of one step, compiled (the production implementation).

:func:`decompose` is the decomposition of docs/maths.md written out, damped near singularities:

    sigma    = smallest singular value of J;  lambda^2 = lambda_max^2 (1 - (sigma/threshold)^2)
               below the threshold, else 0 (damped least squares, Nakamura and Maciejewski)
    J^+      = J^T (J J^T + lambda^2 I)^-1
    J_N      = polar(J_N' - J^+ J J_N'),   dJ_N = -J^+ dJ J_N      (transported basis)
    Lambda   = (J M^-1 J^T + lambda^2 s I)^-1,   s = tr(J M^-1 J^T) / tr(J J^T)
    J#       = M^-1 J^T Lambda
    Xi       = J_N^T M J_N,   J_N# = Xi^-1 J_N^T M,   theta = J_N# v,   dx = J v
    dXi      = dJ_N^T M J_N + J_N^T dM J_N + J_N^T M dJ_N,   dM = C + C^T
    d(J_N#)/dt = Xi^-1 (dJ_N^T M + J_N^T dM - dXi J_N#)
    J_e^-1   = [J#, J_N],   dJ_e = [dJ; d(J_N#)/dt]
    mu_e     = J_e^-T (C - M J_e^-1 dJ_e) J_e^-1

Away from singularities (lambda = 0) every identity of docs/maths.md holds to round-off;
below the threshold the terms stay bounded and the decoupling is approximate. The products
are the in-place ones of :mod:`vffnull.kernel.linalg` (``mm(A, B, out, beta, alpha)``: out =
beta out + alpha A B), on scratch arrays allocated once per call.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from vffnull.kernel.layout import (
    STATUS_FAILED,
    STATUS_OK,
    decomposition_offsets,
    decomposition_views,
)
from vffnull.kernel.linalg import mm, mmt, mtm, mv
from vffnull.kernel.polar import _polar
from vffnull.kernel.spd import _cholesky, _cholesky_solve, _sigma_min, _spd_inv

__all__ = ["decompose", "decompose_into", "decompose_views"]


@njit(cache=True, error_model="numpy")
def decompose(M, Minv, C, J, dJ, v, J_N_prev, policy, J_N_next):
    """Decompose the dynamics at one state (the module docstring's formulas).

    Returns ``(out, status)``: see :func:`decompose_into`, whose arguments these are.
    """
    out = np.empty(decomposition_offsets(M.shape[0], J.shape[0])[-1])
    status = decompose_into(M, Minv, C, J, dJ, v, J_N_prev, policy, J_N_next, out)
    return out, status


@njit(cache=True, error_model="numpy")
def decompose_into(M, Minv, C, J, dJ, v, J_N_prev, policy, J_N_next, out):
    """Decompose the dynamics at one state into ``out`` (the module docstring's formulas).

    Args:
        M: Mass matrix [kg m^2], (n, n).
        Minv: Its inverse, (n, n).
        C: Coriolis matrix, (n, n).
        J: Task Jacobian [m/rad], (m, n).
        dJ: Its time derivative, (m, n).
        v: Joint velocity, (n,).
        J_N_prev: The previous null-space basis, (n, r).
        policy: (threshold [m/rad], lambda_max [m/rad]) of the singularity damping, (2,).
        J_N_next: Written with the new basis J_N, (n, r) (the caller's own copy of it, for
            the next step).

        out: Written with the packed decomposition (see
            :func:`vffnull.kernel.layout.decomposition_offsets`).

    Returns:
        ``STATUS_OK``, or ``STATUS_FAILED`` (a factorisation failed; ``out`` then holds
        sigma_min and lambda^2 only).
    """
    return decompose_views(
        M,
        Minv,
        C,
        J,
        dJ,
        v,
        J_N_prev,
        policy,
        J_N_next,
        decomposition_views(out, J.shape[1], J.shape[0]),
    )


@njit(cache=True, error_model="numpy")
def decompose_views(M, Minv, C, J, dJ, v, J_N_prev, policy, J_N_next, views):
    """:func:`decompose_into`, writing into ``views``, the parts of the packed output as
    :func:`vffnull.kernel.layout.decomposition_views` returns them (a caller that also
    computes the law from them unpacks the buffer once)."""
    n = M.shape[0]
    m = J.shape[0]
    r = n - m
    J_N, dJ_N, Lambda, J_sharp, Xi, J_N_sharp, dJ_N_sharp, mu_e, theta, dx, JMinv, scalars = views
    # scratch
    mm_a = np.empty((m, m))
    mm_b = np.empty((m, m))
    nm = np.empty((n, m))
    mr = np.empty((m, r))
    nr_a = np.empty((n, r))
    nr_b = np.empty((n, r))
    rr = np.empty((r, r))
    rn = np.empty((r, n))
    nn_a = np.empty((n, n))
    nn_b = np.empty((n, n))
    nn_c = np.empty((n, n))

    # singularity: sigma_min of J and the damping lambda^2 it calls for
    JJt = mm_a
    mmt(J, J, JJt)
    sigma = _sigma_min(J, JJt)
    threshold, lam_max = policy[0], policy[1]
    lam2 = 0.0
    if sigma < threshold:
        lam2 = lam_max * lam_max * (1.0 - (sigma / threshold) ** 2)
    scalars[0] = sigma
    scalars[1] = lam2
    tr_jjt = 0.0
    for i in range(m):
        tr_jjt += JJt[i, i]

    # transported null-space basis: J^+ = J^T (J J^T + lambda^2 I)^-1
    for i in range(m):
        JJt[i, i] += lam2
    if not _spd_inv(JJt, mm_b):
        return STATUS_FAILED
    J_pinv = nm
    mtm(J, mm_b, J_pinv)
    mm(J, J_N_prev, mr)  # J J_N'
    nr_a[:, :] = J_N_prev
    mm(J_pinv, mr, nr_a, 1.0, -1.0)  # J_N' - J^+ J J_N'
    if not _polar(nr_a, J_N):
        return STATUS_FAILED
    J_N_next[:, :] = J_N
    mm(dJ, J_N, mr)  # dJ J_N
    mm(J_pinv, mr, dJ_N, 0.0, -1.0)

    # task inertia Lambda and the inertia-weighted inverse J#
    mm(J, Minv, JMinv)
    mv(J, v, dx)
    Lambda_inv = mm_a
    mmt(JMinv, J, Lambda_inv)
    if lam2 > 0.0:
        tr_l = 0.0
        for i in range(m):
            tr_l += Lambda_inv[i, i]
        scale = tr_l / max(tr_jjt, 1e-300)
        for i in range(m):
            Lambda_inv[i, i] += lam2 * scale
    if not _spd_inv(Lambda_inv, Lambda):
        return STATUS_FAILED
    mtm(JMinv, Lambda, J_sharp)

    # null-space inertia Xi, J_N# and theta
    MJ_N = nr_a
    mm(M, J_N, MJ_N)
    mtm(J_N, MJ_N, Xi)
    L = np.zeros((r, r))
    if not _cholesky(Xi, L):
        return STATUS_FAILED
    _cholesky_solve(L, MJ_N.T, J_N_sharp)
    mv(J_N_sharp, v, theta)

    # d(J_N#)/dt
    dM = nn_a
    for i in range(n):
        for j in range(n):
            dM[i, j] = C[i, j] + C[j, i]
    dXi = rr
    mtm(dJ_N, MJ_N, dXi)
    mm(dM, J_N, nr_b)
    mtm(J_N, nr_b, dXi, 1.0)
    mtm(MJ_N, dJ_N, dXi, 1.0)
    mtm(dJ_N, M, rn)
    mtm(J_N, dM, rn, 1.0)
    mm(dXi, J_N_sharp, rn, 1.0, -1.0)
    _cholesky_solve(L, rn, dJ_N_sharp)

    # coupling mu_e = J_e^-T (C - M J_e^-1 dJ_e) J_e^-1
    J_e_inv = nn_a
    J_e_inv[:, :m] = J_sharp
    J_e_inv[:, m:] = J_N
    dJ_e = nn_b
    dJ_e[:m, :] = dJ
    dJ_e[m:, :] = dJ_N_sharp
    mm(J_e_inv, dJ_e, nn_c)  # J_e^-1 dJ_e
    dJ_e[:, :] = C
    mm(M, nn_c, dJ_e, 1.0, -1.0)  # C - M J_e^-1 dJ_e
    mm(dJ_e, J_e_inv, nn_c)
    mtm(J_e_inv, nn_c, mu_e)
    return STATUS_OK
