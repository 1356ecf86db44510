"""The torque of one step and its parts (:class:`ControlTorque`), a read-only packed record."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from vffnull.dynamics import Terms
from vffnull.dynamics.packed import freeze, part, torque_slices

__all__ = ["ControlTorque", "not_finite_torque", "task_inputs"]


class ControlTorque(NamedTuple):
    """The commanded torque and its parts; every array is a read-only view of ``packed``.

    Attributes:
        packed: The law's packed output (see :mod:`vffnull.kernel.layout`).
        n: Joints.
        m: Task dimension.
        term_names: The null-space terms, in the order of :attr:`tau_terms`.
    """

    packed: np.ndarray
    n: int
    m: int
    term_names: tuple[str, ...]

    @classmethod
    def from_parts(
        cls,
        *,
        tau_task: np.ndarray,
        tau_null: np.ndarray,
        tau_terms: np.ndarray,
        e: np.ndarray,
        s: np.ndarray,
        F_x: np.ndarray,
        F_theta: np.ndarray,
        leakage: float,
        term_names: tuple[str, ...],
    ) -> ControlTorque:
        """Pack the parts computed by a law written with numpy (tau = tau_task + tau_null)."""
        parts = (tau_task + tau_null, tau_task, tau_null, tau_terms, e, s, F_x, F_theta, [leakage])
        packed = np.concatenate([np.ravel(p) for p in parts]).astype(float, copy=False)
        return cls(freeze(packed), int(tau_task.shape[0]), int(e.shape[0]), term_names)

    def _part(self, index: int, shape: tuple[int, ...] | None = None) -> np.ndarray:
        spans = torque_slices(self.n, self.m, len(self.term_names))
        return part(self.packed, spans[index], shape)

    @property
    def tau(self) -> np.ndarray:
        """Commanded joint torque [N m], (n,)."""
        return self.packed[: self.n]  # (the first part: read on every tick, so sliced here)

    @property
    def tau_task(self) -> np.ndarray:
        """g + J^T F_x [N m], (n,) (the paper's law; for other laws, see their docstring)."""
        return self._part(1)

    @property
    def tau_null(self) -> np.ndarray:
        """The null-space torque J_N#^T F_theta [N m], (n,)."""
        return self._part(2)

    @property
    def tau_terms(self) -> np.ndarray:
        """Each null-space term's share J_N#^T J_N^T tau_k [N m], (k, n)."""
        return self._part(3, (len(self.term_names), self.n))

    @property
    def e(self) -> np.ndarray:
        """Task error x - x_r [m], (m,)."""
        start = (3 + len(self.term_names)) * self.n  # (after tau, tau_task, tau_null, tau_terms)
        return self.packed[start : start + self.m]

    @property
    def s(self) -> np.ndarray:
        """Sliding variable [m/s], (m,)."""
        return self._part(5)

    @property
    def F_x(self) -> np.ndarray:
        """Task-space force [N], (m,)."""
        return self._part(6)

    @property
    def F_theta(self) -> np.ndarray:
        """Null-space generalised force, (r,)."""
        return self._part(7)

    @property
    def leakage(self) -> float:
        """|J M^-1 tau_null| [m/s^2]: the task acceleration the null-space torque produces."""
        return float(self.packed[-1])

    def term_torque(self, name: str) -> np.ndarray:
        """The share of the null-space term ``name`` [N m], (n,); zeros if there is none."""
        if name not in self.term_names:
            return np.zeros(self.n)
        return self.tau_terms[self.term_names.index(name)]

    @property
    def tau_field(self) -> np.ndarray:
        """The force field's share of tau_null [N m], (n,) (zeros without a field term)."""
        return self.term_torque("field")


def not_finite_torque(terms: Terms, tau: np.ndarray, inputs: dict[str, np.ndarray]) -> str:
    """The message of a step whose inputs are finite but whose torque tau (n,) is not (an
    overflow): the joints, and the largest magnitude of each input (``inputs``: the task
    inputs and the null-space terms' torques by name, see :func:`task_inputs`), to say which
    one is out of range."""
    joints = [int(i) for i in np.flatnonzero(~np.isfinite(tau))]
    arrays = {"q": terms.q, "v": terms.v, **inputs}
    sizes = ", ".join(
        f"{k} {float(np.max(np.abs(a))):.3g}" for k, a in arrays.items() if np.size(a)
    )
    return (
        f"the torque is not finite at joints {joints} (indices) although every input is; the "
        f"largest magnitudes: {sizes}: an input, a term's torque or a gain is too large for "
        "floating point"
    )


def task_inputs(
    task: np.ndarray, tau_in: np.ndarray, term_names: tuple[str, ...]
) -> dict[str, np.ndarray]:
    """The law's inputs by name, for :func:`not_finite_torque`: the rows x_r, dx_r, ddx_r and
    f_hat of ``task`` (4, m), and each term's torque, row k of ``tau_in`` (k, n)."""
    out = dict(zip(("x_r", "dx_r", "ddx_r", "f_hat"), task, strict=True))
    out.update({f"term {name!r}": row for name, row in zip(term_names, tau_in, strict=True)})
    return out
