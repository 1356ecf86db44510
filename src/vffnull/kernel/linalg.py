"""Small dense products, compiled: the vocabulary of the decomposition and law kernels.

Each writes its result into ``out`` (nothing is allocated): ``out = beta out + alpha op(A) op(B)``
with op the identity or the transpose, as the name says (``mm``: A B, ``mtm``: A^T B, ``mmt``:
A B^T; ``mv``: A x, ``mtv``: A^T x; with beta = 0, ``out``'s old entries are not read). For the
matrices of a controller step (n <= 10 or so)
plain loops are faster than a BLAS call, and writing in place avoids the allocation and
reference counting of a temporary per product.
"""

from __future__ import annotations

from numba import njit

__all__ = ["mm", "mmt", "mtm", "mtv", "mv"]


@njit(cache=True, error_model="numpy")
def mm(A, B, out, beta=0.0, alpha=1.0):
    """out = beta out + alpha A B."""
    p, q = A.shape
    s = B.shape[1]
    for i in range(p):
        for j in range(s):
            t = 0.0
            for k in range(q):
                t += A[i, k] * B[k, j]
            out[i, j] = alpha * t if beta == 0.0 else beta * out[i, j] + alpha * t


@njit(cache=True, error_model="numpy")
def mtm(A, B, out, beta=0.0, alpha=1.0):
    """out = beta out + alpha A^T B."""
    q, p = A.shape
    s = B.shape[1]
    for i in range(p):
        for j in range(s):
            t = 0.0
            for k in range(q):
                t += A[k, i] * B[k, j]
            out[i, j] = alpha * t if beta == 0.0 else beta * out[i, j] + alpha * t


@njit(cache=True, error_model="numpy")
def mmt(A, B, out, beta=0.0, alpha=1.0):
    """out = beta out + alpha A B^T."""
    p, q = A.shape
    s = B.shape[0]
    for i in range(p):
        for j in range(s):
            t = 0.0
            for k in range(q):
                t += A[i, k] * B[j, k]
            out[i, j] = alpha * t if beta == 0.0 else beta * out[i, j] + alpha * t


@njit(cache=True, error_model="numpy")
def mv(A, x, out, beta=0.0, alpha=1.0):
    """out = beta out + alpha A x."""
    p, q = A.shape
    for i in range(p):
        t = 0.0
        for k in range(q):
            t += A[i, k] * x[k]
        out[i] = alpha * t if beta == 0.0 else beta * out[i] + alpha * t


@njit(cache=True, error_model="numpy")
def mtv(A, x, out, beta=0.0, alpha=1.0):
    """out = beta out + alpha A^T x."""
    q, p = A.shape
    for i in range(p):
        t = 0.0
        for k in range(q):
            t += A[k, i] * x[k]
        out[i] = alpha * t if beta == 0.0 else beta * out[i] + alpha * t
