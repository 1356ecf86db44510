"""What a null-space term and a law may read at one step."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import pinocchio as pin

from vffnull.dynamics import Terms

__all__ = ["StepContext"]


class StepContext(NamedTuple):
    """What a null-space term reads at one step.

    The terms run before the decomposition: the law decomposes the dynamics and maps the sum
    of their torques through the null space in one compiled call (see
    :meth:`vffnull.control.PaperLaw.decompose_and_torque`), so a term sees the state and the
    step's dynamic terms, not J_N. A term that needs null-space quantities computes them from
    ``terms`` (J, M, ...).

    Attributes:
        t: Time [s].
        q: Configuration, (nq,).
        v: Joint velocity, (n,).
        terms: The step's dynamic terms (M, C, g, J, dJ, ...); its arrays are the step's own.
        obstacle_positions: Obstacle centres [m], (O, 3).
        data: The step's Pinocchio data (joint placements ``oMi`` and Jacobians ``J`` of q
            are computed): read it during the call, never write it or keep it.
        read_all: The caller will read every output of this step: a term may compute now
            what it would otherwise defer (the field's far distances).
    """

    t: float
    q: np.ndarray
    v: np.ndarray
    terms: Terms
    obstacle_positions: np.ndarray
    data: pin.Data
    read_all: bool
