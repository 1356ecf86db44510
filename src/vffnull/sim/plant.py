"""The plant: Pinocchio's forward dynamics (ABA), integrated with RK4 on the configuration
manifold.

One step of length h from (q, v) with the torque held constant:

    k_i = (v_i, a_i),  a_i = aba(q_i, v_i, tau + J_tip(q_i)^T f(t_i))
    q_2 = integrate(q, h/2 v_1),  q_3 = integrate(q, h/2 v_2),  q_4 = integrate(q, h v_3)
    q'  = integrate(q, h (v_1 + 2 v_2 + 2 v_3 + v_4) / 6)
    v'  = v + h (a_1 + 2 a_2 + 2 a_3 + a_4) / 6

The stages are taken in the tangent space at q (``pin.integrate``), so continuous joints stay
on the unit circle.

Joint dynamics (``sim.joint_dynamics = "urdf"``): the URDF's ``<dynamics damping friction>``
(Pinocchio's ``model.damping`` D and ``model.friction`` F, per joint) act on the plant,

    M dv/dt + C v + g = tau + J_tip^T f - D v - F tanh(v / v_s),

a viscous damping and a Coulomb friction smoothed over v_s [rad/s or m/s]
(:data:`FRICTION_VELOCITY` by default), so that the right-hand side stays smooth for RK4. The
controller does not model them (its law assumes M dv/dt + C v + g = tau). Both make the plant
stiffer: RK4 stays stable while h lambda_max(M^-1 (D + F / v_s)) < 2.78;
:func:`joint_dynamics_stiffness` gives that figure.

Each stage's increments and the final weighted sums are one compiled call each
(:func:`vffnull.kernel.rk4_stage`, :func:`vffnull.kernel.rk4_combine`: numpy's operations in
numpy's order).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pinocchio as pin

from vffnull.errors import ScenarioError, StateError
from vffnull.kernel import RK4_ROWS, all_finite, rk4_combine, rk4_stage
from vffnull.model.robot import Robot
from vffnull.model.state import as_real, check_configuration, check_vector

__all__ = [
    "FRICTION_VELOCITY",
    "JOINT_DYNAMICS",
    "Plant",
    "check_joint_dynamics",
    "check_plant_inputs",
    "joint_dynamics_stiffness",
]

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED

#: the values of ``sim.joint_dynamics``
JOINT_DYNAMICS = ("none", "urdf")
#: the velocity v_s [rad/s or m/s] over which the Coulomb friction is smoothed (tanh(v / v_s))
FRICTION_VELOCITY = 0.05


def check_joint_dynamics(
    joint_dynamics: str, friction_velocity: float, force: object = None
) -> None:
    """A plant's ``joint_dynamics``, ``friction_velocity`` [rad/s or m/s] and ``force``,
    checked (both plants take them).

    Raises:
        ScenarioError: An unknown ``joint_dynamics``, a ``friction_velocity`` not a number
            > 0, or a ``force`` that is neither None nor a function.
    """
    if force is not None and not callable(force):
        raise ScenarioError(
            f"plant: force must be a function of time giving the tip force [N], (3,), or None, "
            f"got {type(force).__name__}"
        )
    if joint_dynamics not in JOINT_DYNAMICS:
        valid = ", ".join(map(repr, JOINT_DYNAMICS))
        raise ScenarioError(f"sim.joint_dynamics = {joint_dynamics!r}; valid: {valid}")
    x = as_real(friction_velocity)
    if x is None or not (math.isfinite(x) and x > 0.0):
        raise ScenarioError(
            f"friction_velocity must be a finite number > 0 [rad/s or m/s], got "
            f"{friction_velocity!r}"
        )


def _urdf_joint_dynamics(robot: Robot) -> tuple[np.ndarray, np.ndarray]:
    """(D, F): the URDF's damping and friction per joint, (n,) each, negative entries 0."""
    damping = np.maximum(np.array(robot.model.damping, dtype=float), 0.0)
    friction = np.maximum(np.array(robot.model.friction, dtype=float), 0.0)
    return damping, friction


def joint_dynamics_stiffness(
    robot: Robot, q: np.ndarray, friction_velocity: float = FRICTION_VELOCITY
) -> float:
    """lambda_max(M^-1 (D + F / v_s)) [1/s] at q: the fastest rate of the URDF's joint
    dynamics (a plant step h must keep h times it below about 2.78 for RK4)."""
    damping, friction = _urdf_joint_dynamics(robot)
    diag = damping + friction / friction_velocity
    if not np.any(diag):
        return 0.0
    M = pin.crba(robot.model, robot.model.createData(), q)
    M = np.triu(M) + np.triu(M, 1).T
    s = np.sqrt(diag)
    return float(np.linalg.eigvalsh(s[:, None] * np.linalg.inv(M) * s[None, :])[-1])


def check_plant_inputs(
    model: pin.Model, q: object, v: object, tau: object, h: object = 1.0, t: object = 0.0
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A plant step's inputs checked: q a configuration (nq,; a continuous joint's (cos, sin)
    on the unit circle), v and tau (nv,) finite real numbers, h a finite number > 0 [s], t a
    finite number [s]; returns q, v, tau as float arrays.

    Raises:
        StateError: Naming the argument, what was found and what is expected.
    """
    q = check_configuration(model, q, "plant: q")
    v = check_vector(v, model.nv, "plant: v", "one velocity per joint")  # type: ignore[arg-type]
    tau = check_vector(tau, model.nv, "plant: tau", "one torque [N m] per joint")  # type: ignore[arg-type]
    step = as_real(h)
    if step is None or not (math.isfinite(step) and step > 0):
        raise StateError(f"plant: h must be a finite number of seconds > 0, got {h!r}")
    now = as_real(t)
    if now is None or not math.isfinite(now):
        raise StateError(f"plant: t must be a finite number of seconds, got {t!r}")
    return q, v, tau


def _force_at(force: Callable[[float], object], t: float) -> np.ndarray:
    """The external tip force [N] at t, (3,), checked."""
    try:
        f = np.asarray(force(t), dtype=float)
    except (TypeError, ValueError) as exc:
        raise StateError(
            f"plant: the external force at t = {t:.4f} s is not 3 numbers [N]: {exc}"
        ) from None
    if f.shape != (3,) or not np.all(np.isfinite(f)):
        raise StateError(
            f"plant: the external force at t = {t:.4f} s must be 3 finite numbers [N] (world "
            f"x, y, z), got {f.tolist()}"
        )
    return f


class Plant:
    """The simulated robot (its own Pinocchio data, separate from the controller's).

    Args:
        robot: The robot model.
        force: External tip force [N] in the world frame as a function of time, or None.
        joint_dynamics: ``"none"`` (M dv/dt + C v + g = tau) or ``"urdf"`` (the URDF's
            damping and smoothed friction act too; module docstring).
        friction_velocity: v_s of the smoothed friction [rad/s or m/s], > 0.

    Raises:
        ScenarioError: An unknown ``joint_dynamics`` or a ``friction_velocity`` not > 0.
    """

    def __init__(
        self,
        robot: Robot,
        force: Callable[[float], np.ndarray] | None = None,
        *,
        joint_dynamics: str = "none",
        friction_velocity: float = FRICTION_VELOCITY,
    ) -> None:
        check_joint_dynamics(joint_dynamics, friction_velocity, force)
        self.model = robot.model
        self.data = robot.model.createData()
        self.tip_id = robot.tip_id
        self.force = force
        self.joint_dynamics = joint_dynamics
        damping, friction = _urdf_joint_dynamics(robot)
        #: (D, F, 1 / v_s) when the URDF's joint dynamics act and are not all zero, else None
        self._dynamics = None
        if joint_dynamics == "urdf" and (np.any(damping) or np.any(friction)):
            self._dynamics = (damping, friction, 1.0 / float(friction_velocity))
        # the RK4 scratch (rows kernel.RK4_ROWS) and views of its rows, reused (the results
        # are new arrays)
        self._nv = robot.nv
        self._S = np.empty((len(RK4_ROWS), robot.nv))
        self._v2, self._v3, self._v4 = self._S[1], self._S[2], self._S[3]
        self._dq = self._S[8]
        self._plain = force is None and self._dynamics is None

    def acceleration(self, t: float, q: np.ndarray, v: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """dv/dt [rad/s^2 or m/s^2], (nv,), under torque tau [N m] and the external force at
        time t [s], at configuration q (nq,) and velocity v (nv,).

        Raises:
            StateError: An input of the wrong shape, not real numbers, or not finite (see
                :func:`check_plant_inputs`), or a force function giving something else than 3
                finite numbers.
        """
        q, v, tau = check_plant_inputs(self.model, q, v, tau, t=t)
        return self._acceleration(t, q, v, tau)

    def _acceleration(self, t: float, q: np.ndarray, v: np.ndarray, tau: np.ndarray) -> np.ndarray:
        if self.force is not None:
            f = _force_at(self.force, t)
            if np.any(f):
                J = pin.computeFrameJacobian(self.model, self.data, q, self.tip_id, _LWA)
                tau = tau + J[:3].T @ f
        if self._dynamics is not None:
            damping, friction, inv_vs = self._dynamics
            tau = tau - damping * v - friction * np.tanh(v * inv_vs)
        # (pin.aba returns a fresh array: no copy needed)
        a: np.ndarray = pin.aba(self.model, self.data, q, v, tau)
        return a

    def step(
        self,
        t: float,
        q: np.ndarray,
        v: np.ndarray,
        tau: np.ndarray,
        h: float,
        *,
        check: bool = True,
    ) -> tuple[np.ndarray, np.ndarray]:
        """One RK4 step of length h [s]; returns (q, v) at t + h (new arrays).

        Args:
            t: Time [s].
            q: Configuration, (nq,).
            v: Velocity [rad/s or m/s], (nv,).
            tau: Joint torque [N m], (nv,), held over the step.
            h: Step [s], > 0.
            check: Check the inputs (the simulator, which made them, does not).

        Raises:
            StateError: An input of the wrong shape, not real numbers, or not finite, or h
                not a finite number > 0 (see :func:`check_plant_inputs`); with ``check``, a
                step whose finite inputs overflow to a non-finite state.
        """
        if check:
            q, v, tau = check_plant_inputs(self.model, q, v, tau, h, t)
        model, integrate = self.model, pin.integrate
        S, dq = self._S, self._dq
        half = 0.5 * h
        if self._plain:  # no force, no joint dynamics: ABA itself
            data, aba = self.data, pin.aba
            rk4_stage(S, v, aba(model, data, q, v, tau), 1, half)
            rk4_stage(S, v, aba(model, data, integrate(model, q, dq), self._v2, tau), 2, half)
            rk4_stage(S, v, aba(model, data, integrate(model, q, dq), self._v3, tau), 3, h)
            a4 = aba(model, data, integrate(model, q, dq), self._v4, tau)
        else:
            accel = self._acceleration
            rk4_stage(S, v, accel(t, q, v, tau), 1, half)
            rk4_stage(S, v, accel(t + half, integrate(model, q, dq), self._v2, tau), 2, half)
            rk4_stage(S, v, accel(t + half, integrate(model, q, dq), self._v3, tau), 3, h)
            a4 = accel(t + h, integrate(model, q, dq), self._v4, tau)
        v_next = np.empty(self._nv)  # (np.empty_like is a Python-level function, slower)
        rk4_combine(S, a4, h, v_next)
        q_next = np.asarray(integrate(model, q, dq))
        if check and not all_finite(q_next, v_next):
            raise StateError(
                f"plant: the step at t = {t:.4f} s from finite inputs gave a non-finite state "
                f"(|v| up to {float(np.max(np.abs(v))):.3g}, |tau| up to "
                f"{float(np.max(np.abs(tau))):.3g}: too large for floating point)"
            )
        return q_next, v_next
