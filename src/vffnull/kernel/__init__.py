"""The numeric core of the controller step, compiled with numba (one call a step, and two for
the field: :func:`select_pairs` and :func:`field_forces` in :mod:`vffnull.kernel.field`).

Between the Pinocchio / coal calls, a step is small dense linear algebra: products of n x n,
m x n and n x r matrices (n <= 7 or so), the inverses of m x m and r x r symmetric positive
definite matrices, the polar factor of an n x r matrix. With numpy each of these is a call of
about 0.5 us whatever its size, and a step needs some sixty of them; compiled, the whole
sequence takes about a microsecond. :func:`step_kernel` computes, from the step's terms, the
previous null-space basis, the reference, q_err and tau_e, everything that
:func:`vffnull.dynamics.decomposition.compute_decomposition` and :func:`vffnull.control.law_paper.compute_torque`
compute on the regular (undamped) path, with the same formulas:

- J_pinv = J^T (J J^T)^-1, J_N = polar(J_N' - J_pinv J J_N'), dJ_N = -J_pinv dJ J_N;
- Lambda = (J M^-1 J^T)^-1, J# = M^-1 J^T Lambda, Xi = J_N^T M J_N, J_N# = Xi^-1 J_N^T M
  (Cholesky), theta = J_N# v;
- the control law with the coupling products of :mod:`vffnull.dynamics.decomposition`'s docstring.

The m x m inverses, the smallest singular value of J and the polar factor for r <= 2 use the
closed forms of :mod:`vffnull.dynamics.decomposition` and :mod:`vffnull.dynamics.nullspace`; the polar factor for
r >= 3 the cyclic Jacobi eigensolver (to round-off), the r x r system a Cholesky solve. Below the
singularity threshold (or if a factorisation fails) the kernel stops and reports it: the caller
then takes the numpy path, which handles the damping. ``cache=True`` keeps the compiled code
across processes.
"""

from vffnull.kernel.cache import cache_present
from vffnull.kernel.field import (
    FIELD_ACTIVE,
    FIELD_BOUND,
    FIELD_EXACT,
    field_forces,
    fold_clearance,
    select_pairs,
)
from vffnull.kernel.layout import STATUS_FAILED, STATUS_OK, STATUS_SINGULAR, layout
from vffnull.kernel.polar import _jacobi_eigh as _jacobi_eigh
from vffnull.kernel.polar import _polar as _polar
from vffnull.kernel.spd import _cholesky as _cholesky
from vffnull.kernel.spd import _cholesky_solve as _cholesky_solve
from vffnull.kernel.spd import _sigma_min as _sigma_min
from vffnull.kernel.spd import _spd_inv as _spd_inv
from vffnull.kernel.step import step_kernel
from vffnull.kernel.vector import all_finite, max_abs, rk4_combine, rk4_stage, tick_norms

__all__ = [
    "FIELD_ACTIVE",
    "FIELD_BOUND",
    "FIELD_EXACT",
    "STATUS_FAILED",
    "STATUS_OK",
    "STATUS_SINGULAR",
    "all_finite",
    "cache_present",
    "field_forces",
    "fold_clearance",
    "layout",
    "max_abs",
    "rk4_combine",
    "rk4_stage",
    "select_pairs",
    "step_kernel",
    "tick_norms",
]
