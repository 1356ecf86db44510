"""The packed layouts of the kernels' outputs, stated once for the kernels and for Python.

A decomposition and a torque are each one flat float64 buffer; these functions give the
offsets of its parts. They are compiled so that the kernels use them, and callable from Python
so that the records (:class:`vffnull.dynamics.Decomposition`,
:class:`vffnull.control.ControlTorque`) read their arrays from the same offsets.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = [
    "DECOMPOSITION_PARTS",
    "STATUS_BAD_INPUT",
    "STATUS_FAILED",
    "STATUS_NOT_FINITE",
    "STATUS_OK",
    "TORQUE_PARTS",
    "decomposition_offsets",
    "decomposition_views",
    "torque_offsets",
]

STATUS_OK = 0
STATUS_FAILED = 1  # a factorisation failed (J J^T, the task inertia or Xi not positive definite)
STATUS_BAD_INPUT = 2  # an input the kernel checks is not finite
STATUS_NOT_FINITE = 3  # the inputs are finite, the torque is not (an overflow)

#: the parts of a packed decomposition, in buffer order (shapes in decomposition_offsets)
DECOMPOSITION_PARTS = (
    "J_N",  # (n, r)
    "dJ_N",  # (n, r)
    "Lambda",  # (m, m)
    "J_sharp",  # (n, m)
    "Xi",  # (r, r)
    "J_N_sharp",  # (r, n)
    "dJ_N_sharp",  # (r, n)
    "mu_e",  # (n, n)
    "theta",  # (r,)
    "dx",  # (m,): J v
    "JMinv",  # (m, n): J M^-1
    "scalars",  # (2,): sigma_min, damping2
)

#: the parts of a packed torque, in buffer order (k null-space terms)
TORQUE_PARTS = (
    "tau",  # (n,)
    "tau_task",  # (n,)
    "tau_null",  # (n,)
    "tau_terms",  # (k, n)
    "e",  # (m,)
    "s",  # (m,)
    "F_x",  # (m,)
    "F_theta",  # (r,)
    "scalars",  # (1,): leakage |J M^-1 tau_null|
)


@njit(cache=True)
def decomposition_offsets(n, m):
    """Start offsets of :data:`DECOMPOSITION_PARTS` and the total size last, (13,) int64."""
    r = n - m
    sizes = (n * r, n * r, m * m, n * m, r * r, r * n, r * n, n * n, r, m, m * n, 2)
    out = np.empty(len(sizes) + 1, dtype=np.int64)
    k = 0
    for i in range(len(sizes)):
        out[i] = k
        k += sizes[i]
    out[len(sizes)] = k
    return out


@njit(cache=True)
def decomposition_views(dec, n, m):
    """The parts of a packed decomposition ``dec`` as views, in :data:`DECOMPOSITION_PARTS`'
    order, shaped (the one unpacking the decomposition and law kernels share)."""
    r = n - m
    o = decomposition_offsets(n, m)
    return (
        dec[o[0] : o[1]].reshape((n, r)),  # J_N
        dec[o[1] : o[2]].reshape((n, r)),  # dJ_N
        dec[o[2] : o[3]].reshape((m, m)),  # Lambda
        dec[o[3] : o[4]].reshape((n, m)),  # J_sharp
        dec[o[4] : o[5]].reshape((r, r)),  # Xi
        dec[o[5] : o[6]].reshape((r, n)),  # J_N_sharp
        dec[o[6] : o[7]].reshape((r, n)),  # dJ_N_sharp
        dec[o[7] : o[8]].reshape((n, n)),  # mu_e
        dec[o[8] : o[9]],  # theta
        dec[o[9] : o[10]],  # dx
        dec[o[10] : o[11]].reshape((m, n)),  # JMinv
        dec[o[11] : o[12]],  # scalars
    )


@njit(cache=True)
def torque_offsets(n, m, k):
    """Start offsets of :data:`TORQUE_PARTS` and the total size last, (10,) int64."""
    r = n - m
    sizes = (n, n, n, k * n, m, m, m, r, 1)
    out = np.empty(len(sizes) + 1, dtype=np.int64)
    j = 0
    for i in range(len(sizes)):
        out[i] = j
        j += sizes[i]
    out[len(sizes)] = j
    return out
