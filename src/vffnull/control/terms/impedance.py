"""The null-space impedance toward a rest configuration: tau = -Kv difference(q_rest, q)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from vffnull.control.context import StepContext
from vffnull.errors import ScenarioError

__all__ = ["ImpedanceTerm"]


class ImpedanceTerm:
    """Joint stiffness toward ``q_rest``: tau = -Kv q_err, q_err = difference(q_rest, q).

    In the paper's law this gives F_theta its -J_N^T Kv q_err (eq. 26, corrected).

    Args:
        model: The robot's Pinocchio model.
        q_rest: Rest configuration, (nq,).
        Kv: Joint stiffness [N m/rad], (n, n).

    Raises:
        ScenarioError: Kv or q_rest of the wrong shape.
    """

    name = "impedance"

    def __init__(self, model: pin.Model, q_rest: np.ndarray, Kv: np.ndarray) -> None:
        self.model = model
        self.q_rest = np.array(q_rest, dtype=float)
        self.Kv = np.array(Kv, dtype=float)
        self.Kv.setflags(write=False)
        self._minus_Kv = -self.Kv
        if self.q_rest.shape != (model.nq,):
            raise ScenarioError(f"q_rest: expected {model.nq} entries, got {self.q_rest.shape}")
        if self.Kv.shape != (model.nv, model.nv):
            raise ScenarioError(f"Kv: expected shape {(model.nv, model.nv)}, got {self.Kv.shape}")

    def torque(self, ctx: StepContext) -> np.ndarray:
        """-Kv difference(q_rest, q) [N m], (n,)."""
        return self._minus_Kv.dot(pin.difference(self.model, self.q_rest, ctx.q))
