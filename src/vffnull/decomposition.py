"""The task / null-space decomposition of the dynamics (the paper's section 3.1, corrected).

With the inertia-weighted inverses (eq. 15) the extended inertia is block diagonal (eq. 16):

    Lambda   = (J M^-1 J^T)^-1                    task inertia, (m, m)
    J#       = M^-1 J^T Lambda                    (n, m)
    Xi       = J_N^T M J_N                        null-space inertia, (r, r)
    J_N#     = Xi^-1 J_N^T M                      eq. 8 with W = M (misprinted there), (r, n)
    J_e      = [J; J_N#],   J_e^-1 = [J#, J_N]    eq. 9 and 12, (n, n)
    mu_e     = J_e^-T (C - M J_e^-1 dJ_e) J_e^-1  the coupling ("eta_e" of eq. 14, misprinted)
    dJ_e     = [dJ; d(J_N#)/dt]
    d(J_N#)/dt = Xi^-1 (dJ_N^T M + J_N^T dM - dXi J_N#)
    dXi      = dJ_N^T M J_N + J_N^T dM J_N + J_N^T M dJ_N

so that Lambda_e d(x_e)/dt + mu_e x_e + J_e^-T g = J_e^-T tau + [f; 0], x_e = [dx; theta].

Singularities: near a configuration where J loses rank, Lambda and J^+ grow without bound.
The smallest singular value sigma of J is watched. Above ``threshold`` nothing changes (all the
identities hold to round-off). Below it, with ``policy="damp"``, the damped least-squares scheme
of Nakamura and Maciejewski is used: with lambda^2 = lambda_max^2 (1 - (sigma/threshold)^2),

    J^+    -> J^T (J J^T + lambda^2 I)^-1
    Lambda -> (J M^-1 J^T + lambda^2 s I)^-1,   s = tr(J M^-1 J^T) / tr(J J^T) [1/kg m^2]

(s turns lambda^2 [m^2/rad^2] into the units of the task's inverse inertia [1/kg]),

which bounds every term (the task and null-space dynamics are then only approximately
decoupled, and the tip tracks less exactly). With ``policy="raise"`` a
:class:`~vffnull.errors.SingularityError` is raised instead.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from .errors import SingularityError
from .nullspace import NullSpaceBasis, NullSpaceFrame
from .terms import Terms

__all__ = ["Decomposition", "SingularityPolicy", "compute_decomposition"]


@dataclass(frozen=True)
class SingularityPolicy:
    """What to do when the task Jacobian nears a singularity.

    Attributes:
        threshold: Smallest singular value of J [m/rad] below which the policy acts.
        mode: ``"damp"`` (damped least squares) or ``"raise"``.
        damping: lambda_max [m/rad], the damping reached at sigma = 0.
    """

    threshold: float = 1e-2
    mode: str = "damp"
    damping: float = 5e-2

    def __post_init__(self) -> None:
        if self.mode not in ("damp", "raise"):
            raise ValueError(f"singularity mode {self.mode!r}: valid modes are 'damp', 'raise'")
        if not self.threshold > 0 or not self.damping > 0:
            raise ValueError("singularity threshold and damping must be > 0")

    def damping_squared(self, sigma_min: float) -> float:
        """lambda^2 [m^2/rad^2] at smallest singular value ``sigma_min``; 0 above threshold.

        Raises:
            SingularityError: Below the threshold with mode ``"raise"``.
        """
        if sigma_min >= self.threshold:
            return 0.0
        if self.mode == "raise":
            raise SingularityError(
                f"the task Jacobian is near a singularity: smallest singular value "
                f"{sigma_min:.3g} < threshold {self.threshold:.3g}; move the reference "
                "away from the workspace boundary or use singularity mode 'damp'"
            )
        return self.damping**2 * (1.0 - (sigma_min / self.threshold) ** 2)


@dataclass(frozen=True)
class Decomposition:
    """All the terms of the decomposition at one step (shapes: n joints, m task, r = n - m).

    Attributes:
        J_N: Null-space basis, (n, r).
        dJ_N: Its time derivative, (n, r).
        Lambda: Task inertia [kg], (m, m).
        J_sharp: Inertia-weighted inverse J#, (n, m).
        Xi: Null-space inertia, (r, r).
        J_N_sharp: J_N#, (r, n).
        dJ_N_sharp: d(J_N#)/dt, (r, n).
        J_e: Extended Jacobian [J; J_N#], (n, n).
        J_e_inv: Its inverse [J#, J_N], (n, n).
        dJ_e: [dJ; d(J_N#)/dt], (n, n).
        mu_e: Coupling matrix, (n, n); blocks mu11 (m, m), mu12 (m, r), mu21 (r, m), mu22 (r, r).
        theta: Null-space velocity J_N# v, (r,).
        sigma_min: Smallest singular value of J [m/rad].
        damping2: lambda^2 applied (0 away from singularities).
    """

    J_N: np.ndarray
    dJ_N: np.ndarray
    Lambda: np.ndarray
    J_sharp: np.ndarray
    Xi: np.ndarray
    J_N_sharp: np.ndarray
    dJ_N_sharp: np.ndarray
    J_e: np.ndarray
    J_e_inv: np.ndarray
    dJ_e: np.ndarray
    mu_e: np.ndarray
    theta: np.ndarray
    sigma_min: float
    damping2: float

    @property
    def m(self) -> int:
        """Task dimension."""
        return int(self.Lambda.shape[0])

    @property
    def mu11(self) -> np.ndarray:
        """Task-task coupling block, (m, m)."""
        return self.mu_e[: self.m, : self.m]

    @property
    def mu12(self) -> np.ndarray:
        """Task-null coupling block, (m, r)."""
        return self.mu_e[: self.m, self.m :]

    @property
    def mu21(self) -> np.ndarray:
        """Null-task coupling block, (r, m)."""
        return self.mu_e[self.m :, : self.m]

    @property
    def mu22(self) -> np.ndarray:
        """Null-null coupling block, (r, r)."""
        return self.mu_e[self.m :, self.m :]

    @property
    def Lambda_e(self) -> np.ndarray:
        """Extended inertia diag(Lambda, Xi), (n, n) (eq. 16)."""
        return sla.block_diag(self.Lambda, self.Xi)


def compute_decomposition(
    terms: Terms,
    basis: NullSpaceBasis,
    policy: SingularityPolicy | None = None,
    *,
    advance: bool = True,
) -> Decomposition:
    """Decompose the dynamics at the state of ``terms``.

    Args:
        terms: The per-step terms.
        basis: The transported null-space basis; advanced to this state if ``advance``.
        policy: Singularity handling (default: damp below sigma = 1e-2 m/rad).
        advance: Move the basis' state to this step (False: evaluate without moving it).

    Raises:
        SingularityError: Near a singularity with the ``"raise"`` policy.
    """
    policy = policy or SingularityPolicy()
    J, dJ, M, Minv, C = terms.J, terms.dJ, terms.M, terms.Minv, terms.C
    m = J.shape[0]
    sigma = np.linalg.svd(J, compute_uv=False)
    sigma_min = float(sigma[-1])
    lam2 = policy.damping_squared(sigma_min)
    JJt = J @ J.T
    J_pinv = J.T @ _spd_inv(JJt + lam2 * np.eye(m))
    frame: NullSpaceFrame = (basis.advance if advance else basis.peek)(J, dJ, J_pinv)
    J_N, dJ_N = frame.J_N, frame.dJ_N
    JMinv = J @ Minv
    # damping of the task inertia: lambda^2 scaled by the inertia seen by the task
    scale = float(np.trace(JMinv @ J.T)) / max(float(np.trace(JJt)), 1e-300)
    Lambda = _spd_inv(JMinv @ J.T + lam2 * scale * np.eye(m))
    J_sharp = JMinv.T @ Lambda
    MJ_N = M @ J_N
    Xi = J_N.T @ MJ_N
    Xi_inv = _spd_inv(Xi)
    J_N_sharp = Xi_inv @ MJ_N.T
    dM = C + C.T
    dXi = dJ_N.T @ MJ_N + J_N.T @ dM @ J_N + MJ_N.T @ dJ_N
    dJ_N_sharp = Xi_inv @ (dJ_N.T @ M + J_N.T @ dM - dXi @ J_N_sharp)
    J_e = np.vstack((J, J_N_sharp))
    J_e_inv = np.hstack((J_sharp, J_N))
    dJ_e = np.vstack((dJ, dJ_N_sharp))
    mu_e = J_e_inv.T @ (C - M @ J_e_inv @ dJ_e) @ J_e_inv
    return Decomposition(
        J_N=J_N,
        dJ_N=dJ_N,
        Lambda=Lambda,
        J_sharp=J_sharp,
        Xi=Xi,
        J_N_sharp=J_N_sharp,
        dJ_N_sharp=dJ_N_sharp,
        J_e=J_e,
        J_e_inv=J_e_inv,
        dJ_e=dJ_e,
        mu_e=mu_e,
        theta=J_N_sharp @ terms.v,
        sigma_min=sigma_min,
        damping2=lam2,
    )


def _spd_inv(A: np.ndarray) -> np.ndarray:
    """Inverse of a symmetric positive definite matrix through its Cholesky factor."""
    c = sla.cho_factor(A)
    inv = sla.cho_solve(c, np.eye(A.shape[0]))
    return 0.5 * (inv + inv.T)
