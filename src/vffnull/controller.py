"""The controller step: per-step terms, decomposition, force field and control law."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .control_law import ControlTorque, Gains, compute_torque
from .decomposition import Decomposition, SingularityPolicy, compute_decomposition
from .field import FieldResult, ForceField
from .nullspace import NullSpaceBasis
from .robot import Robot
from .state import check_vector
from .terms import Terms, TermsComputer

__all__ = ["Controller", "ControllerStep"]


@dataclass(frozen=True)
class ControllerStep:
    """Everything one controller step computed.

    Attributes:
        torque: The commanded torque and its parts.
        terms: The per-step terms.
        decomposition: The task / null-space decomposition.
        field: The force field's distances, forces and torque (None without a field).
        leakage: |J M^-1 tau_null| [m/s^2]: the task acceleration the null-space torque
            produces (zero up to round-off when the decoupling is right).
    """

    torque: ControlTorque
    terms: Terms
    decomposition: Decomposition
    field: FieldResult | None
    leakage: float

    @property
    def tau(self) -> np.ndarray:
        """The commanded joint torque [N m], (n,)."""
        return self.torque.tau


class Controller:
    """Task tracking with null-space impedance and a virtual force field.

    Args:
        robot: The robot model.
        gains: The gains.
        q_rest: Stiffness reference configuration, (nq,).
        field: The force field, or None.
        policy: What to do near singularities of the task Jacobian.
    """

    def __init__(
        self,
        robot: Robot,
        gains: Gains,
        q_rest: np.ndarray,
        field: ForceField | None = None,
        policy: SingularityPolicy | None = None,
    ) -> None:
        self.robot = robot
        self.gains = gains
        self.q_rest = check_vector(q_rest, robot.nq, "q_rest", "a configuration")
        self.field = field
        self.policy = policy or SingularityPolicy()
        self.terms = TermsComputer(robot)
        self.basis: NullSpaceBasis | None = None
        self._zero_n = np.zeros(robot.nv)
        self._no_obstacles = np.zeros((0, 3))

    def reset(self) -> None:
        """Forget the null-space basis (it restarts from the SVD at the next step)."""
        self.basis = None

    def step(
        self,
        q: np.ndarray,
        v: np.ndarray,
        x_r: np.ndarray,
        dx_r: np.ndarray,
        ddx_r: np.ndarray,
        obstacle_positions: np.ndarray | None = None,
        f_hat: np.ndarray | None = None,
        t: float = 0.0,
    ) -> ControllerStep:
        """Compute the torque at state (q, v).

        Args:
            q: Configuration, (nq,).
            v: Velocity, (n,).
            x_r: Reference position [m], (m,).
            dx_r: Reference velocity [m/s], (m,).
            ddx_r: Reference acceleration [m/s^2], (m,).
            obstacle_positions: Obstacle centres [m], (O, 3).
            f_hat: Measured external tip force, task components [N], (m,).
            t: Time [s] (for messages).
        """
        terms = self.terms.compute(q, v)
        if self.basis is None:
            self.basis = NullSpaceBasis(terms.J)
        dec = compute_decomposition(terms, self.basis, self.policy)
        result = None
        tau_e = self._zero_n
        if self.field is not None:
            positions = obstacle_positions if obstacle_positions is not None else self._no_obstacles
            # q given: distances the force does not need are computed only when read
            result = self.field.compute(self.terms.data, positions, t, q=terms.q)
            tau_e = result.tau_e
        q_err = pin.difference(self.robot.model, self.q_rest, terms.q)
        torque = compute_torque(terms, dec, self.gains, x_r, dx_r, ddx_r, q_err, tau_e, f_hat)
        leak = terms.J.dot(terms.Minv.dot(torque.tau_null))
        leakage = math.sqrt(leak.dot(leak))
        return ControllerStep(torque, terms, dec, result, leakage)
