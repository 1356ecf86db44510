"""The polar factor A (A^T A)^-1/2, compiled: closed forms for r <= 2, the cyclic Jacobi
eigensolver otherwise."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["_jacobi_eigh", "_polar"]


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
