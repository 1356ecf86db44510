"""The numeric core of the controller step, compiled with numba (one call a step).

Between the Pinocchio / coal calls, a step is small dense linear algebra: products of n x n,
m x n and n x r matrices (n <= 7 or so), the inverses of m x m and r x r symmetric positive
definite matrices, the polar factor of an n x r matrix. With numpy each of these is a call of
about 0.5 us whatever its size, and a step needs some sixty of them; compiled, the whole
sequence takes about a microsecond. :func:`step_kernel` computes, from the step's terms, the
previous null-space basis, the reference, q_err and tau_e, everything that
:func:`vffnull.decomposition.compute_decomposition` and :func:`vffnull.control_law.compute_torque`
compute on the regular (undamped) path, with the same formulas:

- J_pinv = J^T (J J^T)^-1, J_N = polar(J_N' - J_pinv J J_N'), dJ_N = -J_pinv dJ J_N;
- Lambda = (J M^-1 J^T)^-1, J# = M^-1 J^T Lambda, Xi = J_N^T M J_N, J_N# = Xi^-1 J_N^T M
  (Cholesky), theta = J_N# v;
- the control law with the coupling products of :mod:`vffnull.decomposition`'s docstring.

The m x m inverses, the smallest singular value of J and the polar factor for r <= 2 use the
closed forms of :mod:`vffnull.decomposition` and :mod:`vffnull.nullspace`; the polar factor for
r >= 3 the cyclic Jacobi eigensolver (to round-off), the r x r system a Cholesky solve. Below the
singularity threshold (or if a factorisation fails) the kernel stops and reports it: the caller
then takes the numpy path, which handles the damping. ``cache=True`` keeps the compiled code
across processes.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = [
    "STATUS_FAILED",
    "STATUS_OK",
    "STATUS_SINGULAR",
    "layout",
    "max_abs",
    "rk4_combine",
    "step_kernel",
    "wrench_torque",
]

STATUS_OK = 0
STATUS_SINGULAR = 1  # sigma_min below the threshold: the caller applies the policy
STATUS_FAILED = 2  # a factorisation failed: the caller takes the numpy path

_SCALARS = 2  # sigma_min, leakage


def layout(n: int, m: int) -> dict[str, tuple[int, tuple[int, ...]]]:
    """Offsets and shapes of the kernel's output buffer: name -> (offset, shape)."""
    r = n - m
    shapes: list[tuple[str, tuple[int, ...]]] = [
        ("tau", (n,)),
        ("tau_task", (n,)),
        ("tau_null", (n,)),
        ("tau_field", (n,)),
        ("e", (m,)),
        ("s", (m,)),
        ("F_x", (m,)),
        ("F_theta", (r,)),
        ("J_N", (n, r)),
        ("dJ_N", (n, r)),
        ("Lambda", (m, m)),
        ("J_sharp", (n, m)),
        ("Xi", (r, r)),
        ("J_N_sharp", (r, n)),
        ("theta", (r,)),
        ("J", (m, n)),
        ("dJ", (m, n)),
        ("x", (m,)),
        ("nle", (n,)),
        ("scalars", (_SCALARS,)),
    ]
    out: dict[str, tuple[int, tuple[int, ...]]] = {}
    k = 0
    for name, shape in shapes:
        out[name] = (k, shape)
        k += int(np.prod(shape))
    out["size"] = (k, ())
    return out


@njit(cache=True, error_model="numpy")
def _spd_inv(A, out):
    """out = A^-1 for symmetric positive definite A (upper triangle read); False if it fails."""
    m = A.shape[0]
    if m == 1:
        out[0, 0] = 1.0 / A[0, 0]
        return True
    if m == 2:
        a, b, d = A[0, 0], A[0, 1], A[1, 1]
        k = 1.0 / (a * d - b * b)
        out[0, 0] = k * d
        out[0, 1] = -k * b
        out[1, 0] = -k * b
        out[1, 1] = k * a
        return True
    if m == 3:
        a, b, c = A[0, 0], A[0, 1], A[0, 2]
        d, e, f = A[1, 1], A[1, 2], A[2, 2]
        c00, c01, c02 = d * f - e * e, c * e - b * f, b * e - c * d
        c11, c12, c22 = a * f - c * c, b * c - a * e, a * d - b * b
        k = 1.0 / (a * c00 + b * c01 + c * c02)
        out[0, 0] = k * c00
        out[0, 1] = k * c01
        out[0, 2] = k * c02
        out[1, 0] = k * c01
        out[1, 1] = k * c11
        out[1, 2] = k * c12
        out[2, 0] = k * c02
        out[2, 1] = k * c12
        out[2, 2] = k * c22
        return True
    L = np.zeros((m, m))
    if not _cholesky(A, L):
        return False
    eye = np.eye(m)
    X = np.empty((m, m))
    _cholesky_solve(L, eye, X)
    for i in range(m):
        for j in range(i + 1, m):
            s = 0.5 * (X[i, j] + X[j, i])
            X[i, j] = s
            X[j, i] = s
    out[:, :] = X
    return True


@njit(cache=True, error_model="numpy")
def _cholesky(A, L):
    """Lower Cholesky factor of A (upper triangle read) into L; False if A is not PD."""
    m = A.shape[0]
    for j in range(m):
        s = A[j, j]
        for k in range(j):
            s -= L[j, k] * L[j, k]
        if not s > 0.0:
            return False
        d = math.sqrt(s)
        L[j, j] = d
        for i in range(j + 1, m):
            t = A[j, i]
            for k in range(j):
                t -= L[i, k] * L[j, k]
            L[i, j] = t / d
    return True


@njit(cache=True, error_model="numpy")
def _cholesky_solve(L, B, X):
    """X = (L L^T)^-1 B, columns of B solved one by one."""
    m, p = B.shape
    y = np.empty(m)
    for c in range(p):
        for i in range(m):
            t = B[i, c]
            for k in range(i):
                t -= L[i, k] * y[k]
            y[i] = t / L[i, i]
        for i in range(m - 1, -1, -1):
            t = y[i]
            for k in range(i + 1, m):
                t -= L[k, i] * X[k, c]
            X[i, c] = t / L[i, i]


@njit(cache=True, error_model="numpy")
def _sigma_min(J, JJt):
    """Smallest singular value of J from JJ^T (closed forms of vffnull.decomposition)."""
    m = JJt.shape[0]
    if m == 1:
        return math.sqrt(JJt[0, 0])
    if m == 2:
        a, b, d = JJt[0, 0], JJt[0, 1], JJt[1, 1]
        big = 0.5 * (a + d) + math.hypot(0.5 * (a - d), b)
        det = a * d - b * b
        return math.sqrt(max(det / big, 0.0)) if big > 0.0 else 0.0
    if m == 3:
        a, b, c = JJt[0, 0], JJt[0, 1], JJt[0, 2]
        d, e, f = JJt[1, 1], JJt[1, 2], JJt[2, 2]
        p1 = b * b + c * c + e * e
        qq = (a + d + f) / 3.0
        a0, d0, f0 = a - qq, d - qq, f - qq
        p2 = a0 * a0 + d0 * d0 + f0 * f0 + 2.0 * p1
        if p2 <= 0.0:
            return math.sqrt(max(qq, 0.0))
        p = (p2 / 6.0) ** 0.5
        det0 = a0 * (d0 * f0 - e * e) - b * (b * f0 - e * c) + c * (b * e - d0 * c)
        half = det0 / (2.0 * p * p * p)
        half = min(max(half, -1.0), 1.0)
        phi = math.acos(half) / 3.0
        l1 = qq + 2.0 * p * math.cos(phi)
        l3 = qq + 2.0 * p * math.cos(phi + 2.0 * math.pi / 3.0)
        l2 = 3.0 * qq - l1 - l3
        det = a * (d * f - e * e) - b * (b * f - e * c) + c * (b * e - d * c)
        if l1 > 0.0 and l2 > 1e-8 * l1:
            return math.sqrt(max(det / (l1 * l2), 0.0))
    _, sv, _ = np.linalg.svd(np.ascontiguousarray(J))
    return sv[-1]


@njit(cache=True, error_model="numpy")
def _jacobi_eigh(S, w, V):
    """Eigen-decomposition S = V diag(w) V^T of a symmetric matrix (cyclic Jacobi)."""
    r = S.shape[0]
    A = S.copy()
    for i in range(r):
        for j in range(r):
            V[i, j] = 1.0 if i == j else 0.0
    for _ in range(100):
        off = 0.0
        diag = 0.0
        for i in range(r):
            diag += A[i, i] * A[i, i]
            for j in range(i + 1, r):
                off += A[i, j] * A[i, j]
        if off <= 1e-32 * diag:
            break
        for p in range(r - 1):
            for q in range(p + 1, r):
                apq = A[p, q]
                if apq == 0.0:
                    continue
                tau = (A[q, q] - A[p, p]) / (2.0 * apq)
                if tau >= 0.0:
                    t = 1.0 / (tau + math.sqrt(1.0 + tau * tau))
                else:
                    t = -1.0 / (-tau + math.sqrt(1.0 + tau * tau))
                c = 1.0 / math.sqrt(1.0 + t * t)
                s = t * c
                for k in range(r):
                    akp, akq = A[k, p], A[k, q]
                    A[k, p] = c * akp - s * akq
                    A[k, q] = s * akp + c * akq
                for k in range(r):
                    apk, aqk = A[p, k], A[q, k]
                    A[p, k] = c * apk - s * aqk
                    A[q, k] = s * apk + c * aqk
                A[p, q] = 0.0
                A[q, p] = 0.0
                for k in range(r):
                    vkp, vkq = V[k, p], V[k, q]
                    V[k, p] = c * vkp - s * vkq
                    V[k, q] = s * vkp + c * vkq
    for i in range(r):
        w[i] = A[i, i]


@njit(cache=True, error_model="numpy")
def _polar(A, out):
    """out = A (A^T A)^-1/2 (closed forms for r <= 2, Jacobi otherwise); False if singular."""
    n, r = A.shape
    S = np.empty((r, r))
    for i in range(r):
        for j in range(r):
            t = 0.0
            for k in range(n):
                t += A[k, i] * A[k, j]
            S[i, j] = t
    if r == 1:
        if not S[0, 0] > 0.0:
            return False
        scale = 1.0 / math.sqrt(S[0, 0])
        for i in range(n):
            out[i, 0] = A[i, 0] * scale
        return True
    R = np.empty((r, r))
    if r == 2:
        a, b, d = S[0, 0], S[0, 1], S[1, 1]
        det = a * d - b * b
        if not det > 0.0:
            return False
        s = math.sqrt(det)
        scale = 1.0 / (s * math.sqrt(a + d + 2.0 * s))
        R[0, 0] = scale * (d + s)
        R[0, 1] = -scale * b
        R[1, 0] = -scale * b
        R[1, 1] = scale * (a + s)
    else:
        w = np.empty(r)
        V = np.empty((r, r))
        _jacobi_eigh(S, w, V)
        for i in range(r):
            if not w[i] > 0.0:
                return False
        for i in range(r):
            for j in range(r):
                t = 0.0
                for k in range(r):
                    t += V[i, k] * V[j, k] / math.sqrt(w[k])
                R[i, j] = t
    for i in range(n):
        for j in range(r):
            t = 0.0
            for k in range(r):
                t += A[i, k] * R[k, j]
            out[i, j] = t
    return True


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
    """The decomposition and the control law of one regular step (see the module docstring).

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


@njit(cache=True, error_model="numpy")
def wrench_torque(Jw, support_t, wrench, tau):
    """tau = sum_i support_i * (Jw^T w_i), w_i = wrench[6 i : 6 i + 6] (the field's torque).

    Jw is the world-frame joint Jacobian (6, n), support_t (L, n) the 0/1 masks of the joints
    that move each link, wrench (6 L,) the links' summed wrenches [f; p x f] (world frame);
    tau (n,) must be zero on entry (outputs are arguments: returning an array costs more).
    """
    L, n = support_t.shape
    for i in range(L):
        k = 6 * i
        if (
            wrench[k] == 0.0
            and wrench[k + 1] == 0.0
            and wrench[k + 2] == 0.0
            and wrench[k + 3] == 0.0
            and wrench[k + 4] == 0.0
            and wrench[k + 5] == 0.0
        ):
            continue
        for j in range(n):
            if support_t[i, j] != 0.0:
                t = 0.0
                for c in range(6):
                    t += Jw[c, j] * wrench[k + c]
                tau[j] += t


@njit(cache=True, error_model="numpy")
def rk4_combine(v, v2, v3, v4, a1, a2, a3, a4, h, dq, v_next):
    """RK4's last stage: dq = h (v + 2 v2 + 2 v3 + v4) / 6, v_next = v + h (a1 + 2 a2 + 2 a3 +
    a4) / 6, written into the given arrays."""
    n = v.shape[0]
    for i in range(n):
        dq[i] = h * (v[i] + 2.0 * v2[i] + 2.0 * v3[i] + v4[i]) / 6.0
        v_next[i] = v[i] + h * (a1[i] + 2.0 * a2[i] + 2.0 * a3[i] + a4[i]) / 6.0


@njit(cache=True, error_model="numpy")
def max_abs(x):
    """max |x_i| (NaN if some x_i is NaN, as numpy's), 0 for an empty x."""
    out = 0.0
    for i in range(x.shape[0]):
        a = abs(x[i])
        if a > out or a != a:
            out = a
            if a != a:
                return a
    return out
