"""The null-space impedance toward a rest configuration: tau = -Kv difference(q_rest, q),
with a constant Kv or the inertia-scaled Kv = omega^2 M(q) (see :mod:`vffnull.control.gains`)."""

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
        Kv: Joint stiffness [N m/rad], (n, n) (unused when ``omega`` > 0).
        omega: W of Kv = W^2 M(q) [rad/s], M the step's mass matrix; 0: the constant Kv.

    Raises:
        ScenarioError: Kv or q_rest of the wrong shape.
    """

    name = "impedance"

    def __init__(
        self, model: pin.Model, q_rest: np.ndarray, Kv: np.ndarray, omega: float = 0.0
    ) -> None:
        self.model = model
        self.omega = float(omega)
        self.q_rest = np.array(q_rest, dtype=float)
        self.q_rest.setflags(write=False)
        self.Kv = np.array(Kv, dtype=float)
        self.Kv.setflags(write=False)
        self._minus_Kv = -self.Kv
        if self.q_rest.shape != (model.nq,):
            raise ScenarioError(f"q_rest: expected {model.nq} entries, got {self.q_rest.shape}")
        if self.Kv.shape != (model.nv, model.nv):
            raise ScenarioError(f"Kv: expected shape {(model.nv, model.nv)}, got {self.Kv.shape}")

    def torque(self, ctx: StepContext) -> np.ndarray:
        """-Kv difference(q_rest, q) [N m], (n,) (Kv = omega^2 M(q) when omega > 0)."""
        q_err = pin.difference(self.model, self.q_rest, ctx.q)
        if self.omega:
            return -(self.omega**2) * ctx.terms.M.dot(q_err)
        return self._minus_Kv.dot(q_err)
