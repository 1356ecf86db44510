"""Metrics updated at every control tick (not only the logged ones): the summary's figures."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from vffnull.kernel import max_abs

__all__ = ["RunningMetrics"]


def _max_abs(x: np.ndarray) -> float:
    """max |x_i| (compiled for a float64 vector)."""
    if isinstance(x, np.ndarray) and x.ndim == 1 and x.dtype == np.float64 and x.size:
        return float(max_abs(x))
    return float(np.abs(x).max())


@dataclass
class RunningMetrics:
    """Metrics updated at every control tick (not only the logged ones).

    Attributes:
        settle_time: Time [s] after which the tracking error counts as "after settling".
        n_links: L.
    """

    settle_time: float
    n_links: int
    ticks: int = 0
    sum_sq_error: float = 0.0
    max_error_after_settle: float = 0.0
    final_error: float = float("nan")
    max_abs_torque: float = 0.0
    max_abs_field_torque: float = 0.0
    max_leakage: float = 0.0
    min_sigma: float = float("inf")
    min_clearance_per_link: np.ndarray = field(default_factory=lambda: np.zeros(0))

    def __post_init__(self) -> None:
        self.min_clearance_per_link = np.full(self.n_links, np.inf)

    def update(
        self,
        t: float,
        error: float,
        tau: np.ndarray,
        tau_e: np.ndarray,
        leakage: float,
        clearance: np.ndarray | None,
        sigma_min: float,
    ) -> None:
        """Fold one tick into the metrics (error [m], torques [N m], clearance [m]).

        ``clearance`` None: the caller folds it in, e.g. with
        :meth:`vffnull.field.FieldResult.fold_clearance` (exact, without deferred distances).
        """
        self.update_scalars(t, error, _max_abs(tau), _max_abs(tau_e), leakage, sigma_min)
        if clearance is not None:
            np.minimum(self.min_clearance_per_link, clearance, out=self.min_clearance_per_link)

    def update_scalars(
        self,
        t: float,
        error: float,
        max_abs_torque: float,
        max_abs_field_torque: float,
        leakage: float,
        sigma_min: float,
    ) -> None:
        """Fold one tick in from its scalars: |e| [m], max |tau_i| and max |tau_e_i| [N m]."""
        self.ticks += 1
        self.sum_sq_error += error * error
        if t >= self.settle_time and error > self.max_error_after_settle:
            self.max_error_after_settle = error
        self.final_error = error
        if max_abs_torque > self.max_abs_torque:
            self.max_abs_torque = max_abs_torque
        if max_abs_field_torque > self.max_abs_field_torque:
            self.max_abs_field_torque = max_abs_field_torque
        if leakage > self.max_leakage:
            self.max_leakage = leakage
        if sigma_min < self.min_sigma:
            self.min_sigma = sigma_min

    @property
    def rms_error(self) -> float:
        """Root mean square of the tip error over all ticks [m]."""
        return float(np.sqrt(self.sum_sq_error / self.ticks)) if self.ticks else float("nan")
