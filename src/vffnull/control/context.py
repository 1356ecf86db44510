"""What a null-space term and a law may read at one step."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import pinocchio as pin

from vffnull.dynamics import Decomposition, Terms

__all__ = ["StepContext"]


class StepContext(NamedTuple):
    """What a null-space term reads at one step (every array read-only).

    Attributes:
        t: Time [s].
        q: Configuration, (nq,).
        v: Joint velocity, (n,).
        terms: The step's dynamic terms (M, C, g, J, dJ, ...).
        decomposition: Its decomposition (J_N, Lambda, Xi, ...).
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
    decomposition: Decomposition
    obstacle_positions: np.ndarray
    data: pin.Data
    read_all: bool
