"""The decomposition and the paper's law of one step in one compiled call (the default path).

:func:`paper_step` runs the decomposition and then the paper's law on the parts of one
unpacked buffer (:func:`vffnull.kernel.decompose_views`, :func:`vffnull.kernel.paper_law_views`:
the functions behind :func:`vffnull.kernel.decompose` and :func:`vffnull.kernel.paper_law`, so
the same numbers as calling those two in turn): a step of the paper's law pays one dispatch
from Python instead of two. It also checks the task inputs. Its outputs are the caller's
arrays: a kernel that returns an array it made pays, at each call, for boxing it (numba
unpickles the array type then), about as much again as a dispatch.
"""

from __future__ import annotations

from numba import njit

from vffnull.kernel.decompose import decompose_views
from vffnull.kernel.law import paper_law_views
from vffnull.kernel.layout import (
    STATUS_BAD_INPUT,
    STATUS_NOT_FINITE,
    STATUS_OK,
    decomposition_views,
)

__all__ = ["paper_step"]


@njit(cache=True, error_model="numpy")
def paper_step(
    M, Minv, C, g, J, dJ, v, x, J_N_prev, J_N_next, policy, task, tau_in, gains, dec, torque
):  # fmt: skip
    """Decomposition and torque of the paper's law at one state.

    Args:
        M, Minv, C, J, dJ, v, J_N_prev, policy, J_N_next: As :func:`decompose_into`.
        g, x, task, tau_in, gains: As :func:`paper_law_into`.
        dec: Written with the packed decomposition (its size: the last of
            :func:`~vffnull.kernel.layout.decomposition_offsets`).
        torque: Written with the packed torque (its size: the last of
            :func:`~vffnull.kernel.layout.torque_offsets`).

    Returns:
        ``STATUS_OK``, ``STATUS_FAILED`` (a factorisation failed; the torque is not
        written) or ``STATUS_BAD_INPUT`` (``task`` has a non-finite entry; nothing is
        written) or ``STATUS_NOT_FINITE`` (the torque tau overflowed: an entry is not
        finite).
    """
    n = M.shape[0]
    m = J.shape[0]
    total = 0.0
    for i in range(task.shape[0]):
        for j in range(task.shape[1]):
            total += task[i, j] * 0.0
    if total != 0.0:  # NaN unless every entry is finite
        return STATUS_BAD_INPUT
    views = decomposition_views(dec, n, m)  # (unpacked once, for both)
    status = decompose_views(M, Minv, C, J, dJ, v, J_N_prev, policy, J_N_next, views)
    if status == STATUS_OK:
        paper_law_views(g, J, x, views, task, tau_in, gains, torque)
        check = 0.0
        for i in range(n):  # tau, the first part (TORQUE_PARTS)
            check += torque[i] * 0.0
        if check != 0.0:  # NaN unless every entry is finite
            status = STATUS_NOT_FINITE
    return status
