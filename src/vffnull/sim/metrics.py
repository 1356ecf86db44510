"""Metrics over every control tick (not only the logged ones): the summary's figures.

:class:`RunningMetrics` accumulates them during a run, one compiled call a tick
(:func:`vffnull.kernel.fold_tick`); :meth:`RunningMetrics.finish` makes the run's immutable
:class:`RunMetrics`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vffnull.kernel import fold_tick

__all__ = ["RunMetrics", "RunningMetrics"]


@dataclass(frozen=True)
class RunMetrics:
    """The metrics of a run (errors [m], torques [N m], leakage [m/s^2], clearance [m]).

    Attributes:
        settle_time: Time [s] after which the tracking error counts as "after settling".
        ticks: Control ticks folded in.
        sum_sq_error: Sum over the ticks of |e|^2 [m^2].
        max_error_after_settle: max |e| over the ticks at t >= settle_time (NaN if none).
        final_error: |e| at the last tick (NaN without ticks).
        max_abs_torque: max_i,t |tau_i|.
        max_abs_field_torque: max_i,t |tau_e_i| (the field's torque before projection).
        max_leakage: max_t |J M^-1 tau_null|.
        min_sigma: Smallest singular value of J seen [m/rad] (inf without ticks).
        min_clearance_per_link: Per link, the smallest distance to an obstacle, (L,)
            (inf without obstacles; read-only).
    """

    settle_time: float
    ticks: int
    sum_sq_error: float
    max_error_after_settle: float
    final_error: float
    max_abs_torque: float
    max_abs_field_torque: float
    max_leakage: float
    min_sigma: float
    min_clearance_per_link: np.ndarray

    @property
    def rms_error(self) -> float:
        """Root mean square of the tip error over all ticks [m] (NaN without ticks)."""
        return float(np.sqrt(self.sum_sq_error / self.ticks)) if self.ticks else float("nan")


#: the accumulator's entries, in the order fold_tick updates them
_ENTRIES = (
    "ticks",
    "sum_sq_error",
    "max_error_after_settle",
    "final_error",
    "max_abs_torque",
    "max_abs_field_torque",
    "max_leakage",
    "min_sigma",
)


class RunningMetrics:
    """The accumulator of :class:`RunMetrics` during a run.

    Args:
        settle_time: Start [s] of the "after settling" window.
        n_links: L, the links whose clearance is tracked.

    Attributes:
        min_clearance_per_link: Running minimum clearance per link [m], (L,); the simulator
            lowers it in place with :meth:`vffnull.field.FieldResult.fold_clearance`.
    """

    def __init__(self, settle_time: float, n_links: int) -> None:
        self.settle_time = float(settle_time)
        self.min_clearance_per_link = np.full(n_links, np.inf)
        # max_error_after_settle starts at -1: "no tick after settling yet"
        self._acc = np.array([0.0, 0.0, -1.0, np.nan, 0.0, 0.0, 0.0, np.inf])

    def fold(
        self,
        t: float,
        e: np.ndarray,
        tau: np.ndarray,
        tau_e: np.ndarray,
        leakage: float,
        sigma_min: float,
    ) -> float:
        """Fold one tick in: task error e [m] (m,), torques [N m] (n,), leakage [m/s^2],
        sigma_min [m/rad]. Returns max |tau_i| (NaN if tau is not finite)."""
        return float(fold_tick(self._acc, t, self.settle_time, e, tau, tau_e, leakage, sigma_min))

    def update(
        self,
        t: float,
        e: np.ndarray,
        tau: np.ndarray,
        tau_e: np.ndarray,
        leakage: float,
        clearance: np.ndarray | None,
        sigma_min: float,
    ) -> None:
        """:meth:`fold`, and lower the clearance minima by ``clearance`` [m] (L,) if given."""
        self.fold(t, np.asarray(e, float), np.asarray(tau, float), np.asarray(tau_e, float),
                  leakage, sigma_min)  # fmt: skip
        if clearance is not None:
            np.minimum(self.min_clearance_per_link, clearance, out=self.min_clearance_per_link)

    @property
    def ticks(self) -> int:
        """Ticks folded in so far."""
        return int(self._acc[0])

    def finish(self) -> RunMetrics:
        """The metrics so far, as an immutable record."""
        values = dict(zip(_ENTRIES, self._acc.tolist(), strict=True))
        if values["max_error_after_settle"] < 0.0:
            values["max_error_after_settle"] = float("nan")
        clearance = self.min_clearance_per_link.copy()
        clearance.setflags(write=False)
        return RunMetrics(
            settle_time=self.settle_time,
            ticks=int(values.pop("ticks")),
            min_clearance_per_link=clearance,
            **values,
        )
