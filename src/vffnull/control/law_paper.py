"""The control law: task tracking plus null-space impedance (the paper's eqs. 19-26, corrected).

Errors (eqs. 19-20, with the sign of eq. 20 corrected):

    e = x - x_r,   dx_s = dx_r - Ks e,   s = dx - dx_s,   ddx_s = ddx_r - Ks (dx - dx_r)

Generalised forces, from the extended dynamics solved for the target closed loops:

    F_x     = Lambda ddx_s + mu11 dx_s - Kp s + mu12 theta - f_hat
    F_theta = Xi dtheta_d + mu22 theta_d - K_theta (theta - theta_d) - J_N^T Kv q_err
              + J_N^T tau_e + mu21 dx
    tau     = g + J^T F_x + J_N#^T F_theta

which give (eq. 23 and 26 with the right coupling terms)

    task:  Lambda ds/dt + (Kp + mu11) s = f - f_hat
    null:  Xi d(theta - theta_d)/dt + (K_theta + mu22)(theta - theta_d) + J_N^T Kv q_err
           = J_N^T tau_e

J_N#^T J_N^T = I - J^T J#^T is the dynamically consistent null-space projector: the null-space
torque J_N#^T F_theta cannot accelerate the tip (J M^-1 J_N#^T = 0).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from vffnull.buffers import buffer_view
from vffnull.dynamics.decomposition import Decomposition
from vffnull.dynamics.terms import Terms
from vffnull.errors import ScenarioError

__all__ = ["ControlTorque", "Gains", "SlidingErrors", "compute_sliding_errors", "compute_torque"]


def _diag(value: float | Sequence[float], size: int, name: str, strict: bool) -> np.ndarray:
    arr = np.atleast_1d(np.asarray(value, dtype=float))
    if arr.size == 1:
        arr = np.full(size, float(arr[0]))
    if arr.shape != (size,):
        raise ScenarioError(
            f"controller.{name}: expected a scalar or {size} values, got {arr.size}"
        )
    if not np.all(np.isfinite(arr)) or np.any(arr < 0) or (strict and np.any(arr == 0)):
        bound = "> 0" if strict else ">= 0"
        raise ScenarioError(f"controller.{name}: every gain must be {bound}, got {arr.tolist()}")
    return np.diag(arr)


@dataclass(frozen=True)
class Gains:
    """Diagonal gain matrices.

    Attributes:
        Ks: Sliding-variable gain [1/s], (m, m).
        Kp: Task damping on s [N s/m = kg/s], (m, m).
        K_theta: Null-space damping, (r, r).
        Kv: Joint stiffness towards q_rest [N m/rad], (n, n).
    """

    Ks: np.ndarray
    Kp: np.ndarray
    K_theta: np.ndarray
    Kv: np.ndarray

    @classmethod
    def from_values(
        cls,
        m: int,
        n: int,
        *,
        Ks: float | Sequence[float],
        Kp: float | Sequence[float],
        K_theta: float | Sequence[float],
        Kv: float | Sequence[float],
    ) -> Gains:
        """Build the gains from scalars or diagonals.

        Raises:
            ScenarioError: A wrong length, or a gain that is negative (or zero for Ks, Kp,
                K_theta).
        """
        return cls(
            Ks=_diag(Ks, m, "Ks", True),
            Kp=_diag(Kp, m, "Kp", True),
            K_theta=_diag(K_theta, n - m, "K_theta", True),
            Kv=_diag(Kv, n, "Kv", False),
        )


@dataclass(frozen=True)
class ControlTorque:
    """The torque of one step and its parts.

    Attributes:
        tau: Commanded joint torque [N m], (n,).
        tau_task: g + J^T F_x [N m], (n,).
        tau_null: J_N#^T F_theta [N m], (n,).
        tau_field: The field's share of tau_null, J_N#^T J_N^T tau_e [N m], (n,).
        e: Task error x - x_r [m], (m,).
        s: Sliding variable [m/s], (m,).
        F_x: Task-space force [N], (m,).
        F_theta: Null-space generalised force, (r,).
    """

    tau: np.ndarray
    tau_task: np.ndarray
    tau_null: np.ndarray
    tau_field: np.ndarray
    e: np.ndarray
    s: np.ndarray
    F_x: np.ndarray
    F_theta: np.ndarray

    @classmethod
    def _from_buffer(
        cls, buf: np.ndarray, views: dict[str, tuple[int, int, tuple[int, ...] | None]]
    ) -> ControlTorque:
        """A torque whose arrays are views of the step kernel's buffer (see
        :mod:`vffnull.kernel`): tau and e, which every caller reads, at once; the others when
        first read."""
        self = object.__new__(cls)
        tau0, tau1, _ = views["tau"]
        e0, e1, _ = views["e"]
        self.__dict__.update(_buf=buf, _views=views, tau=buf[tau0:tau1], e=buf[e0:e1])
        return self

    def __getattr__(self, name: str) -> Any:
        # only called for attributes not yet in __dict__: views of a kernel's buffer
        d = self.__dict__
        if name in _BUFFER_FIELDS and "_buf" in d:
            value = d[name] = buffer_view(d["_buf"], d["_views"], name)
            return value
        raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")


_BUFFER_FIELDS = ("tau", "tau_task", "tau_null", "tau_field", "e", "s", "F_x", "F_theta")


class SlidingErrors(NamedTuple):
    """The task errors of eqs. 19-20 at one step, each (m,).

    Attributes:
        dx: Tip velocity J v [m/s].
        e: Task error x - x_r [m].
        dx_s: Reference of the sliding variable dx_r - Ks e [m/s].
        s: Sliding variable dx - dx_s [m/s].
        ddx_s: Its derivative's reference ddx_r - Ks (dx - dx_r) [m/s^2].
    """

    dx: np.ndarray
    e: np.ndarray
    dx_s: np.ndarray
    s: np.ndarray
    ddx_s: np.ndarray


def compute_sliding_errors(
    terms: Terms, gains: Gains, x_r: np.ndarray, dx_r: np.ndarray, ddx_r: np.ndarray
) -> SlidingErrors:
    """e, dx_s, s and ddx_s from the reference (eqs. 19-20, the module docstring's signs)."""
    dx = terms.J.dot(terms.v)
    e = terms.x - x_r
    dx_s = dx_r - gains.Ks.dot(e)
    s = dx - dx_s
    ddx_s = ddx_r - gains.Ks.dot(dx - dx_r)
    return SlidingErrors(dx, e, dx_s, s, ddx_s)


def compute_torque(
    terms: Terms,
    dec: Decomposition,
    gains: Gains,
    x_r: np.ndarray,
    dx_r: np.ndarray,
    ddx_r: np.ndarray,
    q_err: np.ndarray,
    tau_e: np.ndarray,
    f_hat: np.ndarray | None = None,
) -> ControlTorque:
    """The paper's control law (corrected as in the module docstring), theta_d = 0.

    Args:
        terms: Per-step terms.
        dec: Their decomposition.
        gains: The gains.
        x_r: Reference position [m], (m,).
        dx_r: Reference velocity [m/s], (m,).
        ddx_r: Reference acceleration [m/s^2], (m,).
        q_err: difference(q_rest, q) [rad or m], (n,).
        tau_e: The field's joint torque [N m], (n,).
        f_hat: Measured external tip force, task components [N], (m,); None: zero.
    """
    J = terms.J
    dx, e, dx_s, s, ddx_s = compute_sliding_errors(terms, gains, x_r, dx_r, ddx_r)
    theta = dec.theta
    # mu11 dx_s + mu12 theta and mu21 dx: products, without forming mu_e (see decomposition)
    F_x = dec.Lambda.dot(ddx_s) - gains.Kp.dot(s) + dec.task_coupling(dx_s, theta)
    if f_hat is not None:
        F_x = F_x - f_hat
    J_N_t = dec.J_N.T
    JN_t_tau_e = J_N_t.dot(tau_e)
    F_theta = (
        JN_t_tau_e
        - J_N_t.dot(gains.Kv.dot(q_err))
        - gains.K_theta.dot(theta)
        + dec.null_coupling(dx)
    )
    tau_task = terms.g + J.T.dot(F_x)
    J_N_sharp_t = dec.J_N_sharp.T
    tau_null = J_N_sharp_t.dot(F_theta)
    return ControlTorque(
        tau=tau_task + tau_null,
        tau_task=tau_task,
        tau_null=tau_null,
        tau_field=J_N_sharp_t.dot(JN_t_tau_e),
        e=e,
        s=s,
        F_x=F_x,
        F_theta=F_theta,
    )
