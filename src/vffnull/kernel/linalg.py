"""Small dense products, compiled: the vocabulary of the decomposition and law kernels.

Each takes arrays of any layout and returns a new C-ordered array. For the matrices of a
controller step (n <= 10 or so) plain loops are faster than a BLAS call.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["mm", "mmt", "mtm", "mtv", "mv"]


@njit(cache=True, error_model="numpy")
def mm(A, B):
    """A B."""
    p, q = A.shape
    s = B.shape[1]
    out = np.zeros((p, s))
    for i in range(p):
        for k in range(q):
            a = A[i, k]
            for j in range(s):
                out[i, j] += a * B[k, j]
    return out


@njit(cache=True, error_model="numpy")
def mtm(A, B):
    """A^T B."""
    q, p = A.shape
    s = B.shape[1]
    out = np.zeros((p, s))
    for k in range(q):
        for i in range(p):
            a = A[k, i]
            for j in range(s):
                out[i, j] += a * B[k, j]
    return out


@njit(cache=True, error_model="numpy")
def mmt(A, B):
    """A B^T."""
    p, q = A.shape
    s = B.shape[0]
    out = np.empty((p, s))
    for i in range(p):
        for j in range(s):
            t = 0.0
            for k in range(q):
                t += A[i, k] * B[j, k]
            out[i, j] = t
    return out


@njit(cache=True, error_model="numpy")
def mv(A, x):
    """A x."""
    p, q = A.shape
    out = np.empty(p)
    for i in range(p):
        t = 0.0
        for k in range(q):
            t += A[i, k] * x[k]
        out[i] = t
    return out


@njit(cache=True, error_model="numpy")
def mtv(A, x):
    """A^T x."""
    q, p = A.shape
    out = np.zeros(p)
    for k in range(q):
        a = x[k]
        for i in range(p):
            out[i] += A[k, i] * a
    return out
