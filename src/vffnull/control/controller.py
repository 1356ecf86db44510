"""The controller step: per-step terms, decomposition, force field and control law.

A step makes the Pinocchio calls of :mod:`vffnull.dynamics.terms`, then the field's coal queries, then
one call of the compiled :func:`vffnull.kernel.step_kernel` for the decomposition and the
control law together (the undamped path). Near a singularity (or if a factorisation fails) it
takes the numpy path instead: :func:`~vffnull.dynamics.decomposition.compute_decomposition` and
:func:`~vffnull.control.law_paper.compute_torque`, which handle the damping. Both give the same
results to round-off; the step's :class:`~vffnull.dynamics.terms.Terms`,
:class:`~vffnull.dynamics.decomposition.Decomposition` and :class:`~vffnull.control.law_paper.ControlTorque`
are the same either way (on the compiled path their arrays are views of the kernel's output,
made when first read).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from vffnull.control.law_inverse_dynamics import compute_torque_inverse_dynamics
from vffnull.control.law_paper import ControlTorque, Gains, compute_torque
from vffnull.dynamics.decomposition import Decomposition, SingularityPolicy, compute_decomposition
from vffnull.dynamics.nullspace import NullSpaceBasis
from vffnull.dynamics.terms import Terms, TermsComputer
from vffnull.errors import ScenarioError
from vffnull.field import FieldResult, ForceField
from vffnull.kernel import STATUS_OK, STATUS_SINGULAR, layout, step_kernel
from vffnull.model.robot import Robot
from vffnull.model.state import check_vector

__all__ = ["Controller", "ControllerStep"]

_LAWS = {"paper": compute_torque, "inverse_dynamics": compute_torque_inverse_dynamics}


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
        law: ``"paper"`` (the design note's law, compiled) or ``"inverse_dynamics"`` (see
            :mod:`vffnull.control.law_inverse_dynamics`; numpy path).

    Raises:
        ScenarioError: An unknown law.
    """

    def __init__(
        self,
        robot: Robot,
        gains: Gains,
        q_rest: np.ndarray,
        field: ForceField | None = None,
        policy: SingularityPolicy | None = None,
        law: str = "paper",
    ) -> None:
        if law not in _LAWS:
            raise ScenarioError(f"controller.law = {law!r}; valid: {', '.join(map(repr, _LAWS))}")
        self.law = law
        self._law = _LAWS[law]
        self.robot = robot
        self.gains = gains
        self.q_rest = check_vector(q_rest, robot.nq, "q_rest", "a configuration")
        self.field = field
        self.policy = policy or SingularityPolicy()
        self.terms = TermsComputer(robot)
        self.basis: NullSpaceBasis | None = None
        self._zero_n = np.zeros(robot.nv)
        self._zero_m = np.zeros(robot.task.dim)
        self._no_obstacles = np.zeros((0, 3))
        n, m = robot.nv, robot.task.dim
        self._rows = np.array(robot.task.rows, dtype=np.int64)
        lay = layout(n, m)
        self._size = lay.pop("size")[0]
        self._views = {
            name: (off, off + int(np.prod(shape)), shape if len(shape) > 1 else None)
            for name, (off, shape) in lay.items()
        }
        self._packed: tuple[Gains, tuple[np.ndarray, ...]] | None = None

    def reset(self) -> None:
        """Forget the null-space basis (it restarts from the SVD at the next step)."""
        self.basis = None

    def _gains(self) -> tuple[np.ndarray, ...]:
        """The gain matrices as float64 C arrays for the kernel (repacked if gains change)."""
        gains = self.gains
        if self._packed is None or self._packed[0] is not gains:
            arrays = tuple(
                np.ascontiguousarray(k, dtype=float)
                for k in (gains.Ks, gains.Kp, gains.K_theta, gains.Kv)
            )
            self._packed = (gains, arrays)
        return self._packed[1]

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
        *,
        defer: bool = True,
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
            defer: Let the field defer what the force does not need (distances, witness
                points) until it is read; False reads everything now (cheaper when the
                caller reads the field's arrays anyway, e.g. on logged ticks).
        """
        q, v, M, Minv, C, g, J6, dJ6, tip = self.terms.raw(q, v)
        if self.basis is None:
            self.basis = NullSpaceBasis(J6[list(self.robot.task.rows)])
        result = None
        tau_e = self._zero_n
        if self.field is not None:
            positions = obstacle_positions if obstacle_positions is not None else self._no_obstacles
            # q given: distances the force does not need are computed only when read
            result = self.field.compute(self.terms.data, positions, t, q=q if defer else None)
            tau_e = result.tau_e
        q_err = pin.difference(self.robot.model, self.q_rest, q)
        x_r = np.asarray(x_r, dtype=float)
        dx_r = np.asarray(dx_r, dtype=float)
        ddx_r = np.asarray(ddx_r, dtype=float)
        f = self._zero_m if f_hat is None else np.asarray(f_hat, dtype=float)
        m = self._zero_m.shape
        buf = np.empty(self._size)
        views = self._views
        status = -1
        shapes_ok = x_r.shape == m and dx_r.shape == m and ddx_r.shape == m and f.shape == m
        if self.law == "paper" and shapes_ok:
            Ks, Kp, K_theta, Kv = self._gains()
            status = step_kernel(
                M,
                Minv,
                C,
                g,
                J6,
                dJ6,
                tip,
                self._rows,
                v,
                self.basis.J_N,
                x_r,
                dx_r,
                ddx_r,
                q_err,
                tau_e,
                f,
                Ks,
                Kp,
                K_theta,
                Kv,
                self.policy.threshold,
                buf,
            )
        if status == STATUS_OK:
            terms = Terms._from_buffer(q, v, M, Minv, C, g, J6, tip, buf, views)
            sigma_min, leakage = buf[-2:].tolist()
            dec = Decomposition._from_buffer(terms, buf, views, sigma_min)
            start, stop, shape = views["J_N"]
            # the next step's basis: a view of this step's output (dec.J_N is the same view)
            self.basis.J_N = dec.__dict__["J_N"] = buf[start:stop].reshape(shape)
            torque = ControlTorque._from_buffer(buf, views)
        else:
            if status == STATUS_SINGULAR:
                self.policy.damping_squared(float(buf[-2]))  # raises with mode "raise"
            terms = self.terms.assemble(q, v, M, Minv, C, g, J6, dJ6, tip)
            dec = compute_decomposition(terms, self.basis, self.policy)
            torque = self._law(terms, dec, self.gains, x_r, dx_r, ddx_r, q_err, tau_e, f_hat)
            leak = terms.J.dot(terms.Minv.dot(torque.tau_null))
            leakage = math.sqrt(leak.dot(leak))
        out = object.__new__(ControllerStep)
        out.__dict__.update(
            torque=torque, terms=terms, decomposition=dec, field=result, leakage=leakage
        )
        return out
