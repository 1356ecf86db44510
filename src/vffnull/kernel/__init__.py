"""The numeric core, compiled with numba: plain functions on arrays, no vffnull imports.

Between the Pinocchio and coal calls, a controller step is small dense linear algebra
(products of n x n, m x n and n x r matrices with n <= 10 or so, inverses of small symmetric
positive definite matrices, a polar factor). With numpy each operation is a call of about
0.5 us whatever its size, and a step needs some sixty; compiled, the whole sequence takes a
few microseconds. The kernels:

- :func:`decompose`: the task / null-space decomposition, damped near singularities
  (:mod:`vffnull.kernel.decompose`);
- :func:`paper_law`: the paper's control law (:mod:`vffnull.kernel.law`);
- :func:`paper_step`: both in one call, the default step (:mod:`vffnull.kernel.step`);
- :func:`force_magnitude` (the force law, stated once), :func:`select_pairs`,
  :func:`field_forces`, :func:`fold_clearance`: the force field;
- :func:`rk4_stage`, :func:`rk4_combine`, :func:`all_finite`, :func:`max_abs`,
  :func:`fold_tick`, :func:`fold_limits`: the plant's integrator and the per-tick figures.

Their outputs are packed buffers whose offsets :mod:`vffnull.kernel.layout` states once. An
independent plain numpy statement of the same decomposition and law is
:class:`vffnull.bench.naive.NaiveController`, the tests' oracle. ``cache=True`` keeps the
compiled code across processes. numba's on-disk cache is keyed by each kernel's own source
file: it does not notice an edit to a helper that a kernel calls (linalg.py, spd.py,
polar.py), so after such an edit delete ``src/vffnull/kernel/__pycache__`` (``make clean``).
"""

from vffnull.kernel.cache import cache_present
from vffnull.kernel.decompose import decompose, decompose_into, decompose_views
from vffnull.kernel.field import (
    FIELD_ACTIVE,
    FIELD_BOUND,
    FIELD_EXACT,
    LAW_CONSTANTS,
    field_forces,
    fold_clearance,
    force_magnitude,
    select_pairs,
    unsaturated_magnitude,
)
from vffnull.kernel.law import paper_law, paper_law_into, paper_law_views
from vffnull.kernel.layout import (
    DECOMPOSITION_PARTS,
    STATUS_BAD_INPUT,
    STATUS_FAILED,
    STATUS_NOT_FINITE,
    STATUS_OK,
    TORQUE_PARTS,
    decomposition_offsets,
    decomposition_views,
    torque_offsets,
)
from vffnull.kernel.limits import fold_limits, fold_step
from vffnull.kernel.step import paper_step
from vffnull.kernel.vector import (
    RK4_ROWS,
    all_finite,
    fold_tick,
    max_abs,
    rk4_combine,
    rk4_stage,
)

__all__ = [
    "DECOMPOSITION_PARTS",
    "FIELD_ACTIVE",
    "FIELD_BOUND",
    "FIELD_EXACT",
    "LAW_CONSTANTS",
    "RK4_ROWS",
    "STATUS_BAD_INPUT",
    "STATUS_FAILED",
    "STATUS_NOT_FINITE",
    "STATUS_OK",
    "TORQUE_PARTS",
    "all_finite",
    "cache_present",
    "decompose",
    "decompose_into",
    "decompose_views",
    "decomposition_offsets",
    "decomposition_views",
    "field_forces",
    "fold_clearance",
    "fold_limits",
    "fold_step",
    "fold_tick",
    "force_magnitude",
    "max_abs",
    "paper_law",
    "paper_law_into",
    "paper_law_views",
    "paper_step",
    "rk4_combine",
    "rk4_stage",
    "select_pairs",
    "torque_offsets",
    "unsaturated_magnitude",
]
