"""The paper's law (``controller.law = "paper"``, the default), eqs. 19-26 corrected.

    F_x     = Lambda ddx_s + mu11 dx_s + mu12 theta - Kp s - f_hat
    F_theta = J_N^T tau_in - K_theta theta + mu21 dx
    tau     = g + J^T F_x + J_N#^T F_theta

with e = x - x_r, dx_s = dx_r - Ks e, s = dx - dx_s, ddx_s = ddx_r - Ks (dx - dx_r), and
tau_in the sum of the null-space terms (the impedance -Kv q_err and the field's tau_e by
default). The closed loop is then

    task:  Lambda ds/dt + (Kp + mu11) s = f - f_hat
    null:  Xi dtheta/dt + (K_theta + mu22) theta = J_N^T tau_in

J_N#^T J_N^T = I - J^T J#^T is the dynamically consistent null-space projector: the null-space
torque cannot accelerate the tip (J M^-1 J_N#^T = 0). The arithmetic is the compiled
:func:`vffnull.kernel.paper_law`.
"""

from __future__ import annotations

from functools import cache

import numpy as np

from vffnull.control.gains import Gains
from vffnull.control.torque import ControlTorque, not_finite_torque, task_inputs
from vffnull.dynamics import Decomposition, NullSpaceBasis, SingularityPolicy, Terms
from vffnull.dynamics.decomposition import decomposition_record
from vffnull.dynamics.packed import decomposition_slices, freeze, torque_slices
from vffnull.errors import StateError
from vffnull.kernel import STATUS_BAD_INPUT, STATUS_NOT_FINITE, paper_law, paper_step

__all__ = ["PaperLaw"]


@cache
def _sizes(n: int, m: int, k: int) -> tuple[int, int]:
    """The sizes of a packed decomposition and a packed torque (n joints, task dimension m,
    k null-space terms)."""
    return decomposition_slices(n, m)[-1][1], torque_slices(n, m, k)[-1][1]


class PaperLaw:
    """The paper's law (module docstring); see :class:`~vffnull.control.laws.base.Law`."""

    name = "paper"

    def torque(
        self,
        terms: Terms,
        dec: Decomposition,
        task: np.ndarray,
        tau_in: np.ndarray,
        gains: Gains,
        term_names: tuple[str, ...],
    ) -> ControlTorque:
        """The torque of one step (see :meth:`vffnull.control.laws.base.Law.torque`)."""
        packed = paper_law(terms.g, terms.J, terms.x, dec.packed, task, tau_in, gains.packed)
        return ControlTorque(freeze(packed), dec.n, dec.m, term_names)

    def decompose_and_torque(
        self,
        terms: Terms,
        basis: NullSpaceBasis,
        policy: SingularityPolicy,
        task: np.ndarray,
        tau_in: np.ndarray,
        gains: Gains,
        term_names: tuple[str, ...],
    ) -> tuple[Decomposition, ControlTorque]:
        """The decomposition and the torque in one compiled call (the controller's default
        path; the same numbers as :func:`~vffnull.dynamics.compute_decomposition` then
        :meth:`torque`). The basis' new state is staged, not committed.

        Raises:
            SingularityError: As :func:`~vffnull.dynamics.compute_decomposition`.
            StateError: ``task`` has a non-finite entry, or the torque is not finite.
        """
        m, n = terms.J.shape
        dec_size, torque_size = _sizes(n, m, tau_in.shape[0])
        dec_packed = np.empty(dec_size)
        torque_packed = np.empty(torque_size)
        status = paper_step(
            terms.M,
            terms.Minv,
            terms.C,
            terms.g,
            terms.J,
            terms.dJ,
            terms.v,
            terms.x,
            basis.previous,
            basis.staged,
            policy.kernel_parameters,
            task,
            tau_in,
            gains.packed,
            dec_packed,
            torque_packed,
        )
        if status == STATUS_BAD_INPUT:
            raise StateError("the reference or f_hat has a non-finite entry")
        if status == STATUS_NOT_FINITE:
            tau = ControlTorque(torque_packed, n, m, term_names).tau
            inputs = task_inputs(task, tau_in, term_names)
            raise StateError(not_finite_torque(terms, tau, inputs))
        dec = decomposition_record(dec_packed, status, terms, policy)
        return dec, ControlTorque(freeze(torque_packed), n, m, term_names)
