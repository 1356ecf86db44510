"""Compiled per-tick fold of the joint- and torque-limit figures of a run (and, with
:func:`fold_step`, of all the running metrics in one call)."""

from __future__ import annotations

from numba import njit

from vffnull.kernel.vector import fold_tick

__all__ = ["fold_limits", "fold_step"]


@njit(cache=True, error_model="numpy")
def fold_limits(acc, q, tau, idx_q, lower, upper, inv_effort, saturated, saturated_leakage):
    """Fold one control tick into the limit figures ``acc`` (9,), in place.

    acc = (min over the ticks and limited joints of the distance to the nearer limit [rad or
    m] (negative beyond it), ticks with some joint beyond a limit, max_i |tau_i| / effort_i,
    ticks with a saturated torque, max leakage |J M^-1 (tau - tau_task)| over those ticks,
    the limited joint (index into idx_q) of that min distance, the joint of that max ratio
    (-1 while none), whether this tick had a joint beyond a limit, whether it was saturated
    (1 or 0: a last tick the plant did not run with is taken off the run's times, see
    :meth:`vffnull.sim.metrics.RunningMetrics.finish`)).

    Args:
        acc: The accumulator, (9,).
        q: Configuration, (nq,).
        tau: The applied torque [N m], (n,).
        idx_q: Configuration index of each limited joint, (k,) int64.
        lower: Their lower limits, (k,).
        upper: Their upper limits, (k,).
        inv_effort: 1 / effort limit per joint, 0 where there is none, (n,).
        saturated: Whether the torque was saturated at this tick.
        saturated_leakage: Its leakage [m/s^2] (read only when saturated).
    """
    worst = 1e300
    worst_i = -1
    for i in range(idx_q.shape[0]):
        x = q[idx_q[i]]
        d = min(x - lower[i], upper[i] - x)
        if d < worst:
            worst = d
            worst_i = i
    if worst < acc[0]:
        acc[0] = worst
        acc[5] = worst_i
    acc[7] = 0.0
    if worst < 0.0:
        acc[1] += 1.0
        acc[7] = 1.0
    ratio = 0.0
    ratio_i = -1
    for i in range(tau.shape[0]):
        r = abs(tau[i]) * inv_effort[i]
        if r > ratio:
            ratio = r
            ratio_i = i
    if ratio > acc[2]:
        acc[2] = ratio
        acc[6] = ratio_i
    acc[8] = 0.0
    if saturated:
        acc[3] += 1.0
        acc[8] = 1.0
        if saturated_leakage > acc[4]:
            acc[4] = saturated_leakage


@njit(cache=True, error_model="numpy")
def fold_step(
    acc, limits_acc, t, settle_time, e, tau, tau_e, leakage, sigma_min, q, idx_q, bounds,
    inv_effort, saturated_leakage,
):  # fmt: skip
    """:func:`vffnull.kernel.fold_tick` and :func:`fold_limits` of one tick in one call.

    ``bounds`` holds the limited joints' lower and upper limits as rows, (2, k);
    ``saturated_leakage`` < 0 means the torque was not saturated. Returns max |tau_i| (NaN
    if tau is not finite).
    """
    max_tau = fold_tick(acc, t, settle_time, e, tau, tau_e, leakage, sigma_min)
    saturated = saturated_leakage >= 0.0
    fold_limits(
        limits_acc, q, tau, idx_q, bounds[0], bounds[1], inv_effort, saturated, saturated_leakage
    )
    return max_tau
