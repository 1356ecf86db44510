"""The protocol every control law follows."""

from __future__ import annotations

from typing import Protocol

import numpy as np

from vffnull.control.context import Reference
from vffnull.control.gains import Gains
from vffnull.control.torque import ControlTorque
from vffnull.dynamics import Decomposition, Terms

__all__ = ["Law"]


class Law(Protocol):
    """A control law: the joint torque from the step's terms, decomposition and reference.

    Attributes:
        name: The name scenarios use (``controller.law``).
    """

    name: str

    def torque(
        self,
        terms: Terms,
        dec: Decomposition,
        ref: Reference,
        tau_in: np.ndarray,
        gains: Gains,
        f_hat: np.ndarray,
        term_names: tuple[str, ...],
    ) -> ControlTorque:
        """The torque of one step.

        Args:
            terms: Per-step terms.
            dec: Their decomposition.
            ref: The tip reference.
            tau_in: The null-space terms' joint torques [N m], (k, n); the law passes them
                through the null space (J_N^T).
            gains: The gains (Ks, Kp, K_theta; Kv belongs to the impedance term).
            f_hat: Measured external tip force, task components [N], (m,).
            term_names: The names of the k terms, for the result.
        """
        ...
