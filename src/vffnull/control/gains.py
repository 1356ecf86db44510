"""The gains of the control law (diagonal matrices built from scalars or per-entry values)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from vffnull.errors import ScenarioError

__all__ = ["Gains"]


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
    out = np.diag(arr)
    out.flags.writeable = False
    return out


@dataclass(frozen=True)
class Gains:
    """Gain matrices (diagonal when built by :meth:`from_values`, then read-only).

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

    @cached_property
    def packed(self) -> np.ndarray:
        """Ks, Kp and K_theta flattened and concatenated, as the compiled law takes them
        (read-only, computed once)."""
        out = np.concatenate([np.ravel(k) for k in (self.Ks, self.Kp, self.K_theta)])
        out = out.astype(float, copy=False)
        out.setflags(write=False)
        return out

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
