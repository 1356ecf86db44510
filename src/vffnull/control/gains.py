"""The gains of the control law: constant diagonal matrices, or inertia-scaled rates.

A gain is given as a scalar or one value per entry (a constant diagonal matrix), or, for Kp,
K_theta and Kv, as an inertia-scaled gain recomputed at every step from the step's inertias:

- ``Kp = Rate(R)``: Kp(q) = R Lambda(q) [kg/s]. The task loop Lambda ds/dt + Kp s = ... then
  reads ds/dt = -R s: s decays at R [1/s] whatever the task inertia.
- ``K_theta = Rate(R)``: K_theta(q) = R Xi(q). The null-space loop Xi dtheta/dt + K_theta theta
  = J_N^T tau_in then reads dtheta/dt = -R theta + Xi^-1 J_N^T tau_in.
- ``Kv = Omega(W)``: Kv(q) = W^2 M(q) [N m/rad]. Its null-space share is J_N^T W^2 M q_err =
  W^2 Xi z with z = J_N# q_err the null-space coordinates of the configuration error
  (J_N^T M J# = 0), so with ``K_theta = Rate(R)`` the null-space motion is, to first order
  (theta = dz/dt, mu22 and dXi/dt left out), the oscillator z'' + R z' + W^2 z = Xi^-1 J_N^T
  tau_other (the other terms' torques): natural frequency W [rad/s] and damping ratio
  R / (2 W) (critically damped at R = 2 W) on any robot. The task part of M q_err is cancelled
  by the projection, so it cannot move the tip.

The compiled law reads Ks, Kp, K_theta and the two rates from :attr:`Gains.packed` (a rate of
0 means "use the matrix"); Kv belongs to the impedance term.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from vffnull.dynamics import Decomposition
from vffnull.errors import ScenarioError
from vffnull.model.state import as_real

__all__ = ["GAIN_MAX", "OMEGA_MAX", "RATE_MAX", "Gains", "Omega", "Rate"]

#: the largest entry of a constant gain (Ks [1/s], Kp [kg/s], K_theta, Kv [N m/rad]): far
#: beyond any gain a sampled loop holds at 100 kHz, and small enough that the law's products
#: stay within floating point
GAIN_MAX = 1e12
#: the largest rate [1/s] of an inertia-scaled gain
RATE_MAX = 1e9
#: the largest omega [rad/s] of ``Kv = { omega }`` (omega^2 M stays within GAIN_MAX scales)
OMEGA_MAX = 1e6


@dataclass(frozen=True)
class Rate:
    """An inertia-scaled gain K(q) = rate * inertia(q) (Lambda for Kp, Xi for K_theta).

    Attributes:
        rate: The decay rate [1/s], > 0.
    """

    rate: float

    def __post_init__(self) -> None:
        x = as_real(self.rate)  # (not a bool: Rate(True) is no rate)
        ok = x is not None and math.isfinite(x)
        if not ok or not 0 < self.rate <= RATE_MAX:
            raise ScenarioError(
                f"a gain's rate must be a number > 0 and <= {RATE_MAX:g} [1/s], got {self.rate!r}"
            )


@dataclass(frozen=True)
class Omega:
    """An inertia-scaled joint stiffness Kv(q) = omega^2 M(q).

    Attributes:
        omega: The natural frequency [rad/s] of the null-space motion, > 0.
    """

    omega: float

    def __post_init__(self) -> None:
        x = as_real(self.omega)
        ok = x is not None and math.isfinite(x)
        if not ok or not 0 < self.omega <= OMEGA_MAX:
            raise ScenarioError(
                f"a gain's omega must be a number > 0 and <= {OMEGA_MAX:g} [rad/s], got "
                f"{self.omega!r}"
            )


def _diag(value: float | Sequence[float], size: int, name: str, strict: bool) -> np.ndarray:
    kinds = {"Kp": "or Rate(R)", "K_theta": "or Rate(R)", "Kv": "or Omega(W)"}
    what = f"controller.{name}: expected a number, a list of numbers {kinds.get(name, '')}"
    if isinstance(value, Rate | Omega) or value is None or isinstance(value, str | bytes):
        raise ScenarioError(f"{what.rstrip()}, got {value!r}")
    try:
        kind = np.asarray(value).dtype.kind
        arr = np.atleast_1d(np.asarray(value, dtype=float)) if kind in "fiu" else None
    except (TypeError, ValueError):
        arr = None
    if arr is None:
        raise ScenarioError(f"{what.rstrip()}, got {value!r}")
    if arr.size == 1:
        arr = np.full(size, float(arr[0]))
    if arr.shape != (size,):
        raise ScenarioError(
            f"controller.{name}: expected a scalar or {size} values, got {arr.size}"
        )
    if not np.all(np.isfinite(arr)) or np.any(arr < 0) or (strict and np.any(arr == 0)):
        bound = "> 0" if strict else ">= 0"
        raise ScenarioError(f"controller.{name}: every gain must be {bound}, got {arr.tolist()}")
    if np.any(arr > GAIN_MAX):
        raise ScenarioError(
            f"controller.{name}: every gain must be <= {GAIN_MAX:g} (beyond what any control "
            f"rate can hold), got {arr.tolist()}"
        )
    return _frozen(np.diag(arr))


def _frozen(a: np.ndarray) -> np.ndarray:
    a.flags.writeable = False
    return a


@dataclass(frozen=True)
class Gains:
    """Gain matrices (diagonal when built by :meth:`from_values`, then read-only).

    ``Gains(...)`` itself takes the matrices as they are (any matrices, e.g. a negative Ks to
    reproduce the paper's printed law; the controller checks their shapes and finiteness and
    keeps a read-only copy, :meth:`copy`); :meth:`from_values` is the checked builder.

    Attributes:
        Ks: Sliding-variable gain [1/s], (m, m).
        Kp: Task damping on s [N s/m = kg/s], (m, m); zeros when ``Kp_rate`` is set (the law
            then uses ``Kp_rate * Lambda(q)``, see :meth:`Kp_at`).
        K_theta: Null-space damping, (r, r); zeros when ``K_theta_rate`` is set
            (``K_theta_rate * Xi(q)``, see :meth:`K_theta_at`).
        Kv: Joint stiffness towards q_rest [N m/rad], (n, n); zeros when ``Kv_omega`` is set
            (``Kv_omega^2 * M(q)``, see :meth:`Kv_at`).
        Kp_rate: R of ``Kp = R Lambda(q)`` [1/s], or 0 for the constant ``Kp``.
        K_theta_rate: R of ``K_theta = R Xi(q)`` [1/s], or 0 for the constant ``K_theta``.
        Kv_omega: W of ``Kv = W^2 M(q)`` [rad/s], or 0 for the constant ``Kv``.
    """

    Ks: np.ndarray
    Kp: np.ndarray
    K_theta: np.ndarray
    Kv: np.ndarray
    Kp_rate: float = 0.0
    K_theta_rate: float = 0.0
    Kv_omega: float = 0.0

    def __post_init__(self) -> None:
        for name in ("Kp_rate", "K_theta_rate", "Kv_omega"):
            value = getattr(self, name)
            if not (
                isinstance(value, int | float)
                and not isinstance(value, bool)
                and math.isfinite(value)
                and value >= 0
            ):
                raise ScenarioError(f"Gains.{name} must be a finite number >= 0, got {value!r}")

    def copy(self) -> Gains:
        """The same gains with read-only copies of the matrices (the controller keeps one:
        the caller's arrays, given to ``Gains(...)`` itself, are then not shared with it).

        Raises:
            ScenarioError: A matrix that is not numbers.
        """
        mats = []
        for name in ("Ks", "Kp", "K_theta", "Kv"):
            try:
                mats.append(_frozen(np.array(getattr(self, name), dtype=float)))
            except (TypeError, ValueError):
                raise ScenarioError(f"Gains.{name}: every entry must be a finite number") from None
        Ks, Kp, K_theta, Kv = mats
        return Gains(Ks, Kp, K_theta, Kv, self.Kp_rate, self.K_theta_rate, self.Kv_omega)

    def check_for(self, m: int, n: int) -> None:
        """Check that these gains fit a task of dimension m on n joints.

        Raises:
            ScenarioError: A gain matrix of another shape than Ks, Kp (m, m), K_theta (r, r)
                with r = n - m, Kv (n, n), or with an entry that is not a finite number (the
                message names the gain, the shape found and the one expected).
        """
        r = n - m
        for name, shape in (("Ks", (m, m)), ("Kp", (m, m)), ("K_theta", (r, r)), ("Kv", (n, n))):
            value = getattr(self, name)
            found = np.shape(value)
            if found != shape:
                hint = " (gains built for another task or robot?)" if len(found) == 2 else ""
                raise ScenarioError(
                    f"Gains.{name}: expected shape {shape} for a task of {m} axes on {n} joints, "
                    f"got {found}{hint}"
                )
            try:
                finite = bool(np.all(np.isfinite(np.asarray(value, dtype=float))))
            except (TypeError, ValueError):
                finite = False
            if not finite:
                raise ScenarioError(f"Gains.{name}: every entry must be a finite number")

    @cached_property
    def packed(self) -> np.ndarray:
        """Ks, Kp and K_theta flattened, then Kp_rate and K_theta_rate, concatenated as the
        compiled law takes them (read-only, computed once)."""
        parts = [np.ravel(k) for k in (self.Ks, self.Kp, self.K_theta)]
        parts.append(np.array([self.Kp_rate, self.K_theta_rate]))
        return _frozen(np.concatenate(parts).astype(float, copy=False))

    @property
    def state_dependent(self) -> bool:
        """Whether some gain is inertia-scaled (recomputed at every step)."""
        return bool(self.Kp_rate or self.K_theta_rate or self.Kv_omega)

    def Kp_at(self, dec: Decomposition) -> np.ndarray:
        """Kp at the step of ``dec``: ``Kp_rate * Lambda`` or the constant ``Kp``, (m, m)."""
        return self.Kp_rate * dec.Lambda if self.Kp_rate else self.Kp

    def K_theta_at(self, dec: Decomposition) -> np.ndarray:
        """K_theta at the step of ``dec``: ``K_theta_rate * Xi`` or the constant, (r, r)."""
        return self.K_theta_rate * dec.Xi if self.K_theta_rate else self.K_theta

    def Kv_at(self, M: np.ndarray) -> np.ndarray:
        """Kv at mass matrix ``M``: ``Kv_omega^2 * M`` or the constant ``Kv``, (n, n)."""
        return self.Kv_omega**2 * M if self.Kv_omega else self.Kv

    @classmethod
    def from_values(
        cls,
        m: int,
        n: int,
        *,
        Ks: float | Sequence[float],
        Kp: float | Sequence[float] | Rate,
        K_theta: float | Sequence[float] | Rate,
        Kv: float | Sequence[float] | Omega,
    ) -> Gains:
        """Build the gains from scalars, diagonals or inertia-scaled gains.

        Args:
            m: Task dimension.
            n: Joints.
            Ks: [1/s], m entries or a scalar.
            Kp: [kg/s], m entries, a scalar, or :class:`Rate`.
            K_theta: r = n - m entries, a scalar, or :class:`Rate`.
            Kv: [N m/rad], n entries, a scalar, or :class:`Omega`.

        Raises:
            ScenarioError: A wrong length, or a gain that is negative (or zero for Ks, Kp,
                K_theta).
        """
        for name, value in (("m", m), ("n", n)):
            if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 1:
                raise ScenarioError(
                    f"Gains.from_values: {name} must be a whole number >= 1, got {value!r}"
                )
        if m > n:
            raise ScenarioError(
                f"Gains.from_values: a task of m = {m} axes needs at least as many joints, n = {n}"
            )
        r = n - m
        kp_rate = Kp.rate if isinstance(Kp, Rate) else 0.0
        kt_rate = K_theta.rate if isinstance(K_theta, Rate) else 0.0
        kv_omega = Kv.omega if isinstance(Kv, Omega) else 0.0
        return cls(
            Ks=_diag(Ks, m, "Ks", True),
            Kp=_frozen(np.zeros((m, m))) if isinstance(Kp, Rate) else _diag(Kp, m, "Kp", True),
            K_theta=(
                _frozen(np.zeros((r, r)))
                if isinstance(K_theta, Rate)
                else _diag(K_theta, r, "K_theta", True)
            ),
            Kv=_frozen(np.zeros((n, n))) if isinstance(Kv, Omega) else _diag(Kv, n, "Kv", False),
            Kp_rate=float(kp_rate),
            K_theta_rate=float(kt_rate),
            Kv_omega=float(kv_omega),
        )
