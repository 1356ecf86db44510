"""A smooth basis J_N of the task's null space, transported along the motion.

Why this basis (see the design note, "Choosing J_N"): its derivative enters the coupling
terms mu_e, so it must be smooth along the motion.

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

The basis depends on the path taken (it has a state); that is fine for a controller.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from scipy.linalg import lapack

from vffnull.errors import SingularityError

__all__ = ["NullSpaceBasis", "NullSpaceFrame", "orthonormal_kernel", "polar_factor"]


class NullSpaceFrame(NamedTuple):
    """The null-space basis at one step.

    Attributes:
        J_N: Orthonormal basis of ker J, shape (n, r).
        dJ_N: Its time derivative along the motion, shape (n, r).
        J_pinv: The (damped) Moore-Penrose inverse of J used for the transport, shape (n, m).
    """

    J_N: np.ndarray
    dJ_N: np.ndarray
    J_pinv: np.ndarray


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


def polar_factor(A: np.ndarray) -> np.ndarray:
    """The orthonormal polar factor A (A^T A)^-1/2 of a full-column-rank A, shape of A.

    S = A^T A is r x r. For r = 1 and r = 2 its inverse square root has a closed form (for 2 x 2,
    with s = sqrt(det S) and t = sqrt(tr S + 2 s), S^-1/2 = (adj S + s I) / (s t)); otherwise it
    comes from LAPACK's symmetric eigensolver (dsyevd) called directly.
    """
    r = A.shape[1]
    S = A.T.dot(A)
    if r == 1:
        return A / math.sqrt(S.item(0, 0))
    if r == 2:
        (a, b), (_, d) = S.tolist()
        s = math.sqrt(a * d - b * b)
        k = 1.0 / (s * math.sqrt(a + d + 2.0 * s))
        return A.dot(np.array(((k * (d + s), -k * b), (-k * b, k * (a + s)))))
    w, V, info = lapack.dsyevd(S)
    if info != 0 or w[0] <= 0.0:
        w, V = np.linalg.eigh(S)
    return A.dot((V / np.sqrt(w)).dot(V.T))


class NullSpaceBasis:
    """The transported null-space basis (its state is the last J_N).

    Args:
        J: The task Jacobian at the start, shape (m, n).
        J_N: Optionally, a starting basis (it is projected onto ker J and orthonormalised).
    """

    def __init__(self, J: np.ndarray, J_N: np.ndarray | None = None) -> None:
        self.m, self.n = J.shape
        self.r = self.n - self.m
        if J_N is None:
            self.J_N = orthonormal_kernel(J)
        else:
            self.J_N = self.project(J, np.linalg.pinv(J), J_N)

    @staticmethod
    def project(J: np.ndarray, J_pinv: np.ndarray, J_N: np.ndarray) -> np.ndarray:
        """Project ``J_N`` onto ker J and re-orthonormalise it (the transport step)."""
        return polar_factor(J_N - J_pinv.dot(J.dot(J_N)))

    def peek(self, J: np.ndarray, dJ: np.ndarray, J_pinv: np.ndarray) -> NullSpaceFrame:
        """The basis and its derivative at a new state, without moving the state.

        Args:
            J: Task Jacobian, shape (m, n).
            dJ: Its time derivative, shape (m, n).
            J_pinv: A right inverse of J (the Moore-Penrose one, or its damped version near a
                singularity), shape (n, m).
        """
        J_N = self.project(J, J_pinv, self.J_N)
        return NullSpaceFrame(J_N, -J_pinv.dot(dJ.dot(J_N)), J_pinv)

    def advance(self, J: np.ndarray, dJ: np.ndarray, J_pinv: np.ndarray) -> NullSpaceFrame:
        """Transport the basis to a new state and return it (see :meth:`peek`)."""
        frame = self.peek(J, dJ, J_pinv)
        self.J_N = frame.J_N
        return frame
