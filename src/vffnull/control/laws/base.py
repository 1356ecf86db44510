"""The protocol every control law follows."""

from __future__ import annotations

from typing import Protocol

import numpy as np

from vffnull.control.gains import Gains
from vffnull.control.torque import ControlTorque
from vffnull.dynamics import Decomposition, Terms

__all__ = ["Law"]


class Law(Protocol):
    """A control law: the joint torque from the step's terms, decomposition and reference.

    A law may also have a method ``decompose_and_torque(terms, basis, policy, task, tau_in,
    gains, term_names) -> (Decomposition, ControlTorque)`` that does both in one go (the
    paper's law: one compiled call); the controller then uses it, and otherwise calls
    :func:`~vffnull.dynamics.compute_decomposition` and :meth:`torque`.

    Attributes:
        name: The name scenarios use (``controller.law``).
    """

    name: str

    def torque(
        self,
        terms: Terms,
        dec: Decomposition,
        task: np.ndarray,
        tau_in: np.ndarray,
        gains: Gains,
        term_names: tuple[str, ...],
    ) -> ControlTorque:
        """The torque of one step.

        Args:
            terms: Per-step terms.
            dec: Their decomposition.
            task: Rows x_r [m], dx_r [m/s], ddx_r [m/s^2] of the tip reference and f_hat
                [N], the measured external tip force (zero if none), (4, m).
            tau_in: The null-space terms' joint torques [N m], (k, n); the law passes them
                through the null space (J_N^T).
            gains: The gains (Ks, Kp, K_theta; Kv belongs to the impedance term).
            term_names: The names of the k terms, for the result.
        """
        ...
