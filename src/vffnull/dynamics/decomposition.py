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

Cost (see ``vffnull bench``): a step computes only what the control law needs, with as few
numpy calls as it can, each exact to round-off:

- the m x m systems (m <= 3: JJ^T, its smallest eigenvalue, Lambda) have closed forms (the
  adjugate of a symmetric matrix; the eigenvalues of a symmetric 2 x 2 or 3 x 3);
- the r x r system of Xi is solved by LAPACK's Cholesky solver (dposv) called directly, for
  J_N# = Xi^-1 J_N^T M without forming Xi^-1;
- J_e, J_e^-1, dJ_e, d(J_N#)/dt and mu_e are formed only when read (they are properties of
  :class:`Decomposition` computed on first access from the step's terms); the control law uses
  the products it needs, :meth:`Decomposition.task_coupling` = [mu11 mu12] [dx_s; theta] and
  :meth:`Decomposition.null_coupling` = mu21 dx. Away from singularities (no damping) they
  have closed forms that need neither d(J_N#)/dt nor mu_e: with J J_N = 0, J J# = I and
  M J# = J^T Lambda,

      [mu11 mu12] [dx_s; theta] = J#^T C u - Lambda dJ u,   u = J# dx_s + J_N theta
      mu21 dx                   = -dJ_N^T J^T Lambda dx - J_N^T C^T J# dx

  (the terms with d(J_N#)/dt vanish: J#^T M J_N = Lambda J J_N = 0 and J_N# J# = 0). With
  damping these identities hold only approximately, so mu_e is formed in full.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.linalg as sla
from scipy.linalg import lapack

from vffnull.buffers import buffer_view
from vffnull.dynamics.nullspace import NullSpaceBasis, NullSpaceFrame
from vffnull.dynamics.terms import Terms
from vffnull.errors import SingularityError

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


_LAZY = ("dJ_N_sharp", "J_e", "J_e_inv", "dJ_e", "mu_e")
_BUFFER_FIELDS = ("J_N", "dJ_N", "Lambda", "J_sharp", "Xi", "J_N_sharp", "theta")


@dataclass(frozen=True)
class Decomposition:
    """All the terms of the decomposition at one step (shapes: n joints, m task, r = n - m).

    ``dJ_N_sharp``, ``J_e``, ``J_e_inv``, ``dJ_e`` and ``mu_e`` are computed on first access.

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

    @classmethod
    def _from_buffer(
        cls,
        terms: Terms,
        buf: np.ndarray,
        views: dict[str, tuple[int, int, tuple[int, ...] | None]],
        sigma_min: float,
    ) -> Decomposition:
        """A decomposition of the regular path (no damping) whose arrays are views of the step
        kernel's buffer, made when first read (see :mod:`vffnull.kernel`)."""
        self = object.__new__(cls)
        self.__dict__.update(
            sigma_min=sigma_min, damping2=0.0, _terms=terms, _buf=buf, _views=views
        )
        return self

    def __getattr__(self, name: str) -> Any:
        # only called for attributes not yet in __dict__: the lazily formed matrices, and the
        # views of a kernel's buffer
        d = self.__dict__
        if name in _BUFFER_FIELDS and "_buf" in d:
            value = d[name] = buffer_view(d["_buf"], d["_views"], name)
            return value
        if name in _LAZY and "_terms" in d:
            self._complete()
            return d[name]
        raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")

    def _complete(self) -> None:
        """Form d(J_N#)/dt, J_e, J_e^-1, dJ_e and mu_e (the design note's formulas)."""
        d = self.__dict__
        terms: Terms = d.pop("_terms")
        M, C, dJ = terms.M, terms.C, terms.dJ
        J_N, dJ_N, J_N_sharp = self.J_N, self.dJ_N, self.J_N_sharp
        MJ_N = M @ J_N
        Xi_inv = _spd_inv(self.Xi)
        dM = C + C.T
        dXi = dJ_N.T @ MJ_N + J_N.T @ dM @ J_N + MJ_N.T @ dJ_N
        dJ_N_sharp = Xi_inv @ (dJ_N.T @ M + J_N.T @ dM - dXi @ J_N_sharp)
        J_e_inv = np.hstack((self.J_sharp, J_N))
        dJ_e = np.vstack((dJ, dJ_N_sharp))
        d["dJ_N_sharp"] = dJ_N_sharp
        d["J_e"] = np.vstack((terms.J, J_N_sharp))
        d["J_e_inv"] = J_e_inv
        d["dJ_e"] = dJ_e
        d["mu_e"] = J_e_inv.T @ (C - M @ J_e_inv @ dJ_e) @ J_e_inv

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

    def task_coupling(self, dx_s: np.ndarray, theta: np.ndarray) -> np.ndarray:
        """[mu11 mu12] [dx_s; theta] = mu11 dx_s + mu12 theta, (m,) (module docstring)."""
        terms: Terms | None = self.__dict__.get("_terms")
        if terms is None or self.damping2 != 0.0:
            return self.mu11.dot(dx_s) + self.mu12.dot(theta)
        u = self.J_sharp.dot(dx_s) + self.J_N.dot(theta)
        return self._CtJ_sharp().T.dot(u) - self.Lambda.dot(terms.dJ.dot(u))

    def null_coupling(self, dx: np.ndarray) -> np.ndarray:
        """mu21 dx, (r,) (module docstring)."""
        terms: Terms | None = self.__dict__.get("_terms")
        if terms is None or self.damping2 != 0.0:
            return self.mu21.dot(dx)
        y = terms.J.T.dot(self.Lambda.dot(dx))
        return -(self.dJ_N.T.dot(y) + self.J_N.T.dot(self._CtJ_sharp().dot(dx)))

    def _CtJ_sharp(self) -> np.ndarray:
        """C^T J# (n, m), computed once per step."""
        d = self.__dict__
        W = d.get("_CtJs")
        if W is None:
            W = d["_CtJs"] = d["_terms"].C.T.dot(self.J_sharp)
        return W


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
    policy = policy or _DEFAULT_POLICY
    J, dJ, M, Minv = terms.J, terms.dJ, terms.M, terms.Minv
    JJt = J.dot(J.T)
    sigma_min = _sigma_min(J, JJt)
    lam2 = policy.damping_squared(sigma_min)
    if lam2 != 0.0:
        JJt = JJt + lam2 * np.eye(J.shape[0])
    J_pinv = J.T.dot(_spd_inv(JJt))
    frame: NullSpaceFrame = (basis.advance if advance else basis.peek)(J, dJ, J_pinv)
    J_N, dJ_N = frame.J_N, frame.dJ_N
    JMinv = J.dot(Minv)
    Lambda_inv = JMinv.dot(J.T)
    if lam2 != 0.0:
        # damping of the task inertia: lambda^2 scaled by the inertia seen by the task
        scale = float(np.trace(Lambda_inv)) / max(float(np.trace(np.dot(J, J.T))), 1e-300)
        Lambda_inv = Lambda_inv + lam2 * scale * np.eye(J.shape[0])
    Lambda = _spd_inv(Lambda_inv)
    J_sharp = JMinv.T.dot(Lambda)
    MJ_N = M.dot(J_N)
    Xi = J_N.T.dot(MJ_N)
    _, J_N_sharp, info = lapack.dposv(Xi, MJ_N.T)
    if info != 0:
        J_N_sharp = np.linalg.solve(Xi, MJ_N.T)
    dec = object.__new__(Decomposition)
    dec.__dict__.update(
        J_N=J_N,
        dJ_N=dJ_N,
        Lambda=Lambda,
        J_sharp=J_sharp,
        Xi=Xi,
        J_N_sharp=J_N_sharp,
        theta=J_N_sharp.dot(terms.v),
        sigma_min=sigma_min,
        damping2=lam2,
        _terms=terms,
    )
    return dec


_DEFAULT_POLICY = SingularityPolicy()


def _sigma_min(J: np.ndarray, JJt: np.ndarray) -> float:
    """Smallest singular value of J (m x n, m <= n) from the eigenvalues of JJ^T."""
    m = JJt.shape[0]
    if m == 1:
        return math.sqrt(JJt.item(0, 0))
    if m == 2:
        (a, b), (_, d) = JJt.tolist()
        big = 0.5 * (a + d) + math.hypot(0.5 * (a - d), b)
        det = a * d - b * b
        return math.sqrt(max(det / big, 0.0)) if big > 0.0 else 0.0
    if m == 3:
        lo = _sym3_smallest_eigenvalue(JJt)
        if lo is not None:
            return math.sqrt(lo)
    return float(np.linalg.svd(J, compute_uv=False)[-1])


def _sym3_smallest_eigenvalue(A: np.ndarray) -> float | None:
    """Smallest eigenvalue of a symmetric positive semi-definite 3 x 3 (None if unreliable).

    The three eigenvalues come from the trigonometric solution of the characteristic cubic;
    the smallest is then det(A) / (l1 l2), which keeps its relative accuracy when it is much
    smaller than the others.
    """
    (a, b, c), (_, d, e), (_, _, f) = A.tolist()
    p1 = b * b + c * c + e * e
    qq = (a + d + f) / 3.0
    a0, d0, f0 = a - qq, d - qq, f - qq
    p2 = a0 * a0 + d0 * d0 + f0 * f0 + 2.0 * p1
    if p2 <= 0.0:
        return max(qq, 0.0)
    p = (p2 / 6.0) ** 0.5
    det0 = a0 * (d0 * f0 - e * e) - b * (b * f0 - e * c) + c * (b * e - d0 * c)
    half = det0 / (2.0 * p * p * p)
    half = min(max(half, -1.0), 1.0)
    phi = math.acos(half) / 3.0
    l1 = qq + 2.0 * p * math.cos(phi)
    l3 = qq + 2.0 * p * math.cos(phi + 2.0 * math.pi / 3.0)
    l2 = 3.0 * qq - l1 - l3
    det = a * (d * f - e * e) - b * (b * f - e * c) + c * (b * e - d * c)
    if l1 <= 0.0 or l2 <= 1e-8 * l1:
        return None
    return max(float(det / (l1 * l2)), 0.0)


def _spd_inv(A: np.ndarray) -> np.ndarray:
    """Inverse of a symmetric positive definite matrix (its upper triangle is read).

    m <= 3: the adjugate over the determinant (exactly symmetric); larger: LAPACK's Cholesky
    inverse (dpotrf, dpotri) called directly.
    """
    m = A.shape[0]
    if m == 1:
        return np.array(((1.0 / A.item(0, 0),),))
    if m == 2:
        (a, b), (_, d) = A.tolist()
        k = 1.0 / (a * d - b * b)
        return np.array(((k * d, -k * b), (-k * b, k * a)))
    if m == 3:
        (a, b, c), (_, d, e), (_, _, f) = A.tolist()
        c00, c01, c02 = d * f - e * e, c * e - b * f, b * e - c * d
        c11, c12, c22 = a * f - c * c, b * c - a * e, a * d - b * b
        k = 1.0 / (a * c00 + b * c01 + c * c02)
        return np.array(
            (
                (k * c00, k * c01, k * c02),
                (k * c01, k * c11, k * c12),
                (k * c02, k * c12, k * c22),
            )
        )
    c, info = lapack.dpotrf(A)
    if info == 0:
        inv, info = lapack.dpotri(c)
    if info != 0:
        return np.linalg.inv(0.5 * (A + A.T))
    return np.triu(inv) + np.triu(inv, 1).T
