"""A smooth basis J_N of the task's null space, transported along the motion.

Why this basis (the design's "Choosing J_N"): its derivative enters the coupling terms mu_e,
so it must be smooth along the motion.

- An SVD or QR basis of ker J recomputed each step is not smooth (signs and rotations jump).
- The "minimal" basis P [-Ja^-1 Jb; I] of a fixed column split is singular wherever Ja is,
  even where J has full rank (the paper's own arm at q4 = 0).
- A transported basis has neither problem. It starts from an orthonormal basis of ker J, and
  each step projects the previous basis onto the new kernel and re-orthonormalises it with the
  polar factor (the orthonormal matrix closest to it, so no sign or rotation jump):

      J_N(q') = polar((I - J(q')^+ J(q')) J_N),   polar(A) = A (A^T A)^-1/2.

  To first order this is the transport law dJ_N/dt = -J^+ dJ J_N, which keeps J J_N = 0 and
  J_N^T J_N = I; it is the derivative of the map q' -> J_N(q') above, so it is what the
  controller uses as dJ_N. It is singular only where J itself loses rank.

The transport itself is part of the compiled decomposition (:func:`vffnull.kernel.decompose`);
:class:`NullSpaceBasis` holds its state, the last J_N. The basis depends on the path taken;
that is fine for a controller.
"""

from __future__ import annotations

import numpy as np

from vffnull.errors import SingularityError, StateError

__all__ = ["NullSpaceBasis", "orthonormal_kernel"]


def orthonormal_kernel(J: np.ndarray) -> np.ndarray:
    """An orthonormal basis of ker J from the SVD, shape (n, n - m).

    Raises:
        SingularityError: J does not have full row rank.
    """
    m = J.shape[0]
    _, s, vt = np.linalg.svd(J)
    if s[-1] <= 1e-12 * max(s[0], 1e-300):
        raise SingularityError(
            f"cannot start the null-space basis: the task Jacobian has rank < {m} "
            f"(singular values {np.array2string(s, precision=3)})"
        )
    return np.ascontiguousarray(vt[m:].T)


class NullSpaceBasis:
    """The state of the transported null-space basis: the last J_N, (n, r).

    The basis is private to its owner: :attr:`J_N` is a copy on read. It keeps two arrays:
    :attr:`previous`, the basis the next decomposition starts from, and :attr:`staged`, which
    the decomposition kernel writes with the new basis; :meth:`commit` makes the staged basis
    the previous one once the step has succeeded.

    Args:
        J: The task Jacobian at the start, shape (m, n).
        J_N: Optionally, a starting basis, (n, r) (it is projected onto ker J and
            orthonormalised at the first decomposition).

    Raises:
        StateError: A starting basis of the wrong shape or not of full column rank.
    """

    def __init__(self, J: np.ndarray, J_N: np.ndarray | None = None) -> None:
        J = np.asarray(J, dtype=float)
        if J.ndim != 2 or J.shape[0] >= J.shape[1] or not np.all(np.isfinite(J)):
            raise StateError(
                f"NullSpaceBasis: J must be a finite (m, n) matrix with m < n, got shape "
                f"{J.shape}" + ("" if np.all(np.isfinite(J)) else " with non-finite entries")
            )
        self.m, self.n = J.shape
        self.r = self.n - self.m
        if J_N is None:
            self._J_N = orthonormal_kernel(J)
            self._staged = np.empty_like(self._J_N)
            return
        start = np.array(J_N, dtype=float)
        if start.shape != (self.n, self.r):
            raise StateError(f"J_N: expected shape {(self.n, self.r)}, got {start.shape}")
        if not np.all(np.isfinite(start)) or np.linalg.matrix_rank(start) < self.r:
            raise StateError("J_N: the starting basis must be finite and of full column rank")
        self._J_N = start
        self._staged = np.empty_like(start)

    def copy(self) -> NullSpaceBasis:
        """An independent basis in the same state (changing one leaves the other as it is)."""
        # (with a starting basis, J gives only the shapes; the basis is kept as it is)
        return NullSpaceBasis(np.zeros((self.m, self.n)), self._J_N)

    @property
    def J_N(self) -> np.ndarray:
        """The last basis (a copy), (n, r)."""
        return self._J_N.copy()

    @property
    def previous(self) -> np.ndarray:
        """The last basis itself, for the decomposition kernel, which only reads it."""
        return self._J_N

    @property
    def staged(self) -> np.ndarray:
        """The array the decomposition kernel writes the new basis into."""
        return self._staged

    def commit(self) -> None:
        """Make the staged basis the one the next step starts from."""
        self._J_N, self._staged = self._staged, self._J_N
