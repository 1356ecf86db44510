"""The task / null-space decomposition of the dynamics (the paper's section 3.1, corrected).

With the inertia-weighted inverses (eq. 15) the extended inertia is block diagonal (eq. 16):

    Lambda   = (J M^-1 J^T)^-1                    task inertia, (m, m)
    J#       = M^-1 J^T Lambda                    (n, m)
    Xi       = J_N^T M J_N                        null-space inertia, (r, r)
    J_N#     = Xi^-1 J_N^T M                      eq. 8 with W = M (misprinted there), (r, n)
    J_e      = [J; J_N#],   J_e^-1 = [J#, J_N]    eq. 9 and 12, (n, n)
    mu_e     = J_e^-T (C - M J_e^-1 dJ_e) J_e^-1  the coupling ("eta_e" of eq. 14, misprinted)
    dJ_e     = [dJ; d(J_N#)/dt]

so that Lambda_e d(x_e)/dt + mu_e x_e + J_e^-T g = J_e^-T tau + [f; 0], x_e = [dx; theta].
Near a singularity of J the decomposition is damped (see
:class:`~vffnull.dynamics.singularity.SingularityPolicy`).

The one implementation is the compiled :func:`vffnull.kernel.decompose` (its docstring has
every formula, damping included); :func:`compute_decomposition` calls it and wraps its packed
output in a :class:`Decomposition`, whose arrays are read-only views of a buffer that nothing
else holds.
"""

from __future__ import annotations

from functools import cache
from typing import NamedTuple, cast

import numpy as np
import scipy.linalg as sla

from vffnull.dynamics.nullspace import NullSpaceBasis
from vffnull.dynamics.packed import decomposition_slices, freeze
from vffnull.dynamics.singularity import SingularityPolicy
from vffnull.dynamics.terms import Terms
from vffnull.errors import SingularityError, StateError
from vffnull.kernel import STATUS_OK, decompose

__all__ = ["Decomposition", "compute_decomposition", "decomposition_record"]


class Decomposition(NamedTuple):
    """The decomposition at one step (shapes: n joints, m task, r = n - m).

    Every array is a read-only view of ``packed`` (or, for J_e and dJ_e, a new array).

    Attributes:
        packed: The kernel's packed output (read-only), see :mod:`vffnull.kernel.layout`.
        J: The task Jacobian it decomposes, (m, n).
        dJ: Its time derivative, (m, n).
    """

    packed: np.ndarray
    J: np.ndarray
    dJ: np.ndarray

    def _part(self, index: int, rows: str, cols: str = "") -> np.ndarray:
        """Part ``index`` of ``packed``, shaped (rows, cols) with each a letter n, m or r."""
        start, stop, shape = _parts(self.J.shape)[index]
        view = self.packed[start:stop]
        return view if shape is None else view.reshape(shape)

    @property
    def n(self) -> int:
        """Joints."""
        return int(self.J.shape[1])

    @property
    def m(self) -> int:
        """Task dimension."""
        return int(self.J.shape[0])

    @property
    def r(self) -> int:
        """Redundancy n - m."""
        return self.n - self.m

    @property
    def J_N(self) -> np.ndarray:
        """Null-space basis, (n, r): J J_N = 0, J_N^T J_N = I."""
        return self._part(0, "n", "r")

    @property
    def dJ_N(self) -> np.ndarray:
        """Its time derivative -J^+ dJ J_N, (n, r)."""
        return self._part(1, "n", "r")

    @property
    def Lambda(self) -> np.ndarray:
        """Task inertia [kg], (m, m)."""
        return self._part(2, "m", "m")

    @property
    def J_sharp(self) -> np.ndarray:
        """Inertia-weighted inverse J# = M^-1 J^T Lambda, (n, m)."""
        return self._part(3, "n", "m")

    @property
    def Xi(self) -> np.ndarray:
        """Null-space inertia J_N^T M J_N, (r, r)."""
        return self._part(4, "r", "r")

    @property
    def J_N_sharp(self) -> np.ndarray:
        """J_N# = Xi^-1 J_N^T M, (r, n)."""
        return self._part(5, "r", "n")

    @property
    def dJ_N_sharp(self) -> np.ndarray:
        """d(J_N#)/dt, (r, n)."""
        return self._part(6, "r", "n")

    @property
    def mu_e(self) -> np.ndarray:
        """Coupling matrix, (n, n); blocks mu11 (m, m), mu12 (m, r), mu21 (r, m), mu22."""
        return self._part(7, "n", "n")

    @property
    def theta(self) -> np.ndarray:
        """Null-space velocity J_N# v, (r,)."""
        return self._part(8, "r")

    @property
    def dx(self) -> np.ndarray:
        """Task velocity J v [m/s], (m,)."""
        return self._part(9, "m")

    @property
    def JMinv(self) -> np.ndarray:
        """J M^-1, (m, n)."""
        return self._part(10, "m", "n")

    @property
    def sigma_min(self) -> float:
        """Smallest singular value of J [m/rad]."""
        return float(self.packed[-2])

    @property
    def damping2(self) -> float:
        """lambda^2 applied [m^2/rad^2] (0 away from singularities)."""
        return float(self.packed[-1])

    @property
    def J_e(self) -> np.ndarray:
        """Extended Jacobian [J; J_N#], (n, n) (eq. 9)."""
        return np.vstack((self.J, self.J_N_sharp))

    @property
    def J_e_inv(self) -> np.ndarray:
        """Its inverse [J#, J_N], (n, n) (eq. 12)."""
        return np.hstack((self.J_sharp, self.J_N))

    @property
    def dJ_e(self) -> np.ndarray:
        """[dJ; d(J_N#)/dt], (n, n)."""
        return np.vstack((self.dJ, self.dJ_N_sharp))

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
        basis: The transported null-space basis; moved to this state if ``advance``.
        policy: Singularity handling (default: damp below sigma = 1e-2 m/rad).
        advance: Move the basis to this step (False: evaluate without moving it; the caller
            may still :meth:`~vffnull.dynamics.NullSpaceBasis.commit` it later, before the
            next decomposition).

    Raises:
        SingularityError: Near a singularity with the ``"raise"`` policy, or where a
            factorisation fails (J has lost rank).
        StateError: An argument of the wrong kind, or a basis of another size than J's.
    """
    _check_arguments(terms, basis, policy)
    policy = policy or _DEFAULT_POLICY
    packed, status = decompose(
        terms.M,
        terms.Minv,
        terms.C,
        terms.J,
        terms.dJ,
        terms.v,
        basis.previous,
        policy.kernel_parameters,
        basis.staged,
    )
    dec = decomposition_record(packed, status, terms, policy)
    if advance:
        basis.commit()
    return dec


def _check_arguments(terms: object, basis: object, policy: object) -> None:
    """Refuse arguments of the wrong kind, and a basis of another size than the task
    Jacobian's (the compiled kernel would read past its arrays)."""
    kinds = (
        ("terms", terms, Terms, "vffnull.dynamics.TermsComputer(robot).compute(q, v)"),
        ("basis", basis, NullSpaceBasis, "vffnull.dynamics.NullSpaceBasis(terms.J)"),
    )
    for name, value, kind, how in kinds:
        if not isinstance(value, kind):
            raise StateError(
                f"compute_decomposition: {name} must be a {kind.__name__} ({how}), got "
                f"{type(value).__name__}"
            )
    if policy is not None and not isinstance(policy, SingularityPolicy):
        raise StateError(
            f"compute_decomposition: policy must be a SingularityPolicy or None, got "
            f"{type(policy).__name__}"
        )
    tm = cast(Terms, terms)
    m, n = np.shape(tm.J)
    expected = {"M": (n, n), "Minv": (n, n), "C": (n, n), "dJ": (m, n), "v": (n,)}
    for name, shape in expected.items():
        found = np.shape(getattr(tm, name))
        if found != shape:
            raise StateError(
                f"compute_decomposition: terms.{name} has shape {found}, expected {shape} "
                f"(J is ({m}, {n})); compute the terms with TermsComputer(robot).compute(q, v)"
            )
    b = cast(NullSpaceBasis, basis)
    if (b.m, b.n) != (m, n):
        raise StateError(
            f"compute_decomposition: the basis was made for a task Jacobian of shape "
            f"({b.m}, {b.n}), these terms' J is ({m}, {n}); make one for them: "
            "NullSpaceBasis(terms.J)"
        )


def decomposition_record(
    packed: np.ndarray, status: int, terms: Terms, policy: SingularityPolicy
) -> Decomposition:
    """The :class:`Decomposition` of a decomposition kernel's output (made read-only), after
    the singularity policy and the kernel's status are checked.

    Raises:
        SingularityError: Below the threshold with the ``"raise"`` policy, or where a
            factorisation failed (J has lost rank).
    """
    dec = Decomposition(freeze(packed), terms.J, terms.dJ)
    if policy.mode == "raise":
        policy.check(dec.sigma_min)
    if status != STATUS_OK:
        raise SingularityError(
            f"the decomposition failed at smallest singular value {dec.sigma_min:.3g} of the "
            "task Jacobian (J J^T, the task inertia or the null-space inertia is not positive "
            "definite)"
        )
    return dec


_DEFAULT_POLICY = SingularityPolicy()

#: the shape of each part of a packed decomposition, in letters (n joints, m task, r = n - m)
_SHAPES = (
    ("n", "r"), ("n", "r"), ("m", "m"), ("n", "m"), ("r", "r"), ("r", "n"), ("r", "n"),
    ("n", "n"), ("r",), ("m",), ("m", "n"), ("s",),
)  # fmt: skip


@cache
def _parts(mn: tuple[int, int]) -> tuple[tuple[int, int, tuple[int, ...] | None], ...]:
    """(start, stop, shape or None for a vector) of each part, for J of shape (m, n)."""
    m, n = mn
    size = {"n": n, "m": m, "r": n - m, "s": 2}
    return tuple(
        (start, stop, tuple(size[d] for d in dims) if len(dims) == 2 else None)
        for (start, stop), dims in zip(decomposition_slices(n, m), _SHAPES, strict=True)
    )
