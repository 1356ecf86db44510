"""Small symmetric positive definite algebra, compiled: closed-form inverses (m <= 3), Cholesky
factor and solve, the smallest singular value of J from J J^T."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["_cholesky", "_cholesky_solve", "_sigma_min", "_spd_inv"]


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
    """Smallest singular value of J from JJ^T (closed forms of vffnull.dynamics.decomposition)."""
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
