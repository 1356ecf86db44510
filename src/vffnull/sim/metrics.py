"""Metrics over every control tick (not only the logged ones): the summary's figures.

:class:`RunningMetrics` accumulates them during a run, one compiled call a tick
(:func:`vffnull.kernel.fold_tick`), and the joint- and torque-limit figures in another
(:func:`vffnull.kernel.fold_limits`); :meth:`RunningMetrics.finish` makes the run's immutable
:class:`RunMetrics`. Like the others, the limit figures are sampled at the control ticks (the
plant's substeps between them are not seen).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from vffnull.control.limits import JointLimits, Saturation
from vffnull.kernel import fold_limits, fold_step, fold_tick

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
        min_joint_limit_margin: Smallest distance of a joint to its nearer position limit
            [rad or m] over the ticks and the limited joints, negative beyond it (inf without
            limited joints or ticks).
        joint_limit_violation_s: Time with some joint beyond a limit [s]: the ticks beyond
            one times the period, but a last tick whose interval the run does not cover.
        max_torque_ratio: max over the ticks and the joints with an effort limit of
            |tau_i| / effort_i, tau the applied torque (NaN without such joints).
        torque_saturated_s: Time with a saturated torque [s] (the saturated ticks whose torque
            the plant ran with, times the period).
        max_saturated_leakage: max |J M^-1 (tau - tau_task)| [m/s^2] over the saturated
            ticks (NaN if the saturated time is 0).
        joint_limit_worst_joint: The joint of ``min_joint_limit_margin`` (None without it).
        torque_ratio_joint: The joint of ``max_torque_ratio`` (None without it).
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
    min_joint_limit_margin: float = np.inf
    joint_limit_violation_s: float = 0.0
    max_torque_ratio: float = np.nan
    torque_saturated_s: float = 0.0
    max_saturated_leakage: float = np.nan
    joint_limit_worst_joint: str | None = None
    torque_ratio_joint: str | None = None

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
        joint_limits: The limited joints (None: none).
        efforts: Effort limit per joint [N m or N], (n,), inf where there is none (None:
            none).
        period: The control period [s] (the time a tick counts for).
        joint_names: The joints' names, (n,), to name the joint of the largest torque ratio
            (empty: not named).

    Attributes:
        min_clearance_per_link: Running minimum clearance per link [m], (L,); the simulator
            lowers it in place with :meth:`vffnull.field.FieldResult.fold_clearance`.
    """

    def __init__(
        self,
        settle_time: float,
        n_links: int,
        *,
        joint_limits: JointLimits | None = None,
        efforts: np.ndarray | None = None,
        period: float = 0.0,
        joint_names: Sequence[str] = (),
    ) -> None:
        self.settle_time = float(settle_time)
        self.min_clearance_per_link = np.full(n_links, np.inf)
        # max_error_after_settle starts at -1: "no tick after settling yet"
        self._acc = np.array([0.0, 0.0, -1.0, np.nan, 0.0, 0.0, 0.0, np.inf])
        # min margin, ticks beyond a limit, max torque ratio, saturated ticks, their leakage,
        # the joints of the margin and of the ratio, the last tick beyond, saturated (see
        # vffnull.kernel.fold_limits)
        self._limits_acc = np.array([np.inf, 0.0, 0.0, 0.0, -1.0, -1.0, -1.0, 0.0, 0.0])
        self._joint_names = tuple(joint_names)
        self.period = float(period)
        lim = joint_limits
        self._limited_names = lim.names if lim is not None else ()
        self._idx_q = lim.idx_q if lim is not None else np.zeros(0, dtype=np.int64)
        if efforts is None:
            self._inv_effort: np.ndarray | None = None
        else:
            effort = np.asarray(efforts, dtype=float)
            self._inv_effort = np.where(np.isfinite(effort) & (effort > 0), 1.0 / effort, 0.0)
        self._has_effort = self._inv_effort is not None and bool(np.any(self._inv_effort))
        # the limited joints' lower and upper limits as rows, (2, k), as the kernel takes them
        limits = (lim.lower, lim.upper) if lim is not None else (np.zeros(0), np.zeros(0))
        self._bounds = np.array(limits, dtype=float).reshape(2, -1)

    def _efforts(self, n: int) -> np.ndarray:
        """1 / effort per joint (0 where none), (n,); zeros when no efforts were given."""
        if self._inv_effort is None:
            self._inv_effort = np.zeros(n)
        return self._inv_effort

    def fold_step(
        self,
        t: float,
        e: np.ndarray,
        tau: np.ndarray,
        tau_e: np.ndarray,
        leakage: float,
        sigma_min: float,
        q: np.ndarray,
        saturation: Saturation | None,
    ) -> float:
        """:meth:`fold` and :meth:`fold_limits` of one tick in one compiled call (the
        simulator's); returns max |tau_i| (NaN if tau is not finite)."""
        leak = -1.0 if saturation is None else saturation.leakage
        acc, limits = self._acc, self._limits_acc
        max_tau = fold_step(
            acc, limits, t, self.settle_time, e, tau, tau_e, leakage, sigma_min, q, self._idx_q,
            self._bounds, self._efforts(tau.shape[0]), leak,
        )  # fmt: skip
        return float(max_tau)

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

    def fold_limits(self, q: np.ndarray, tau: np.ndarray, saturation: Saturation | None) -> None:
        """Fold one tick's joint-limit and torque figures in: configuration q (nq,), the
        applied torque tau [N m] (n,), the step's saturation (None: not saturated)."""
        saturated = saturation is not None
        leak = saturation.leakage if saturation is not None else 0.0
        lower, upper = self._bounds
        fold_limits(
            self._limits_acc, q, tau, self._idx_q, lower, upper, self._efforts(tau.shape[0]),
            saturated, leak,
        )  # fmt: skip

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

    def finish(self, last_applied: bool = True) -> RunMetrics:
        """The metrics so far, as an immutable record.

        Args:
            last_applied: Whether the plant ran with the last folded tick's torque (False for
                a completed run's last tick, and for a tick whose run stopped before its plant
                step): its period then counts in neither the saturated time nor the time
                beyond a limit, the run not covering it.
        """
        values = dict(zip(_ENTRIES, self._acc.tolist(), strict=True))
        if values["max_error_after_settle"] < 0.0:
            values["max_error_after_settle"] = float("nan")
        clearance = self.min_clearance_per_link.copy()
        clearance.setflags(write=False)
        margin, beyond, ratio, saturated, leak, worst, ratio_joint, last_beyond, last_saturated = (
            self._limits_acc.tolist()
        )
        if not last_applied:  # (its interval is not run)
            beyond, saturated = beyond - last_beyond, saturated - last_saturated
        return RunMetrics(
            settle_time=self.settle_time,
            ticks=int(values.pop("ticks")),
            min_clearance_per_link=clearance,
            **values,
            min_joint_limit_margin=margin if self._idx_q.size else np.inf,
            joint_limit_violation_s=beyond * self.period,
            max_torque_ratio=ratio if self._has_effort else np.nan,
            torque_saturated_s=saturated * self.period,
            max_saturated_leakage=leak if saturated else np.nan,
            joint_limit_worst_joint=_name(self._limited_names, worst),
            torque_ratio_joint=(
                _name(self._joint_names, ratio_joint) if self._has_effort else None
            ),
        )


def _name(names: Sequence[str], index: float) -> str | None:
    """``names[index]``, or None for the accumulator's -1 (or without names)."""
    i = int(index)
    return names[i] if 0 <= i < len(names) else None
