"""Compiled vector helpers: RK4's stages, finiteness, max |x|, a tick's running metrics."""

from __future__ import annotations

from numba import njit

__all__ = ["RK4_ROWS", "all_finite", "fold_tick", "max_abs", "rk4_combine", "rk4_stage"]


#: rows of the RK4 scratch array S, (9, n): the stage velocities, the stage accelerations, dq
RK4_ROWS = ("v", "v2", "v3", "v4", "a1", "a2", "a3", "a4", "dq")


@njit(cache=True, error_model="numpy")
def rk4_stage(S, v, a, stage, c):
    """RK4 stage ``stage`` (1, 2 or 3) in the scratch array S (rows :data:`RK4_ROWS`): keep
    its acceleration a as a_stage, and write dq = c v_stage (the tangent step to the next
    stage's q) and v_{stage+1} = v + c a (numpy's operations in numpy's order). Stage 1 also
    keeps v."""
    n = v.shape[0]
    if stage == 1:
        for i in range(n):
            S[0, i] = v[i]
    for i in range(n):
        S[3 + stage, i] = a[i]
        S[8, i] = c * S[stage - 1, i]
        S[stage, i] = v[i] + c * a[i]


@njit(cache=True, error_model="numpy")
def rk4_combine(S, a4, h, v_next):
    """RK4's last stage: dq = h (v + 2 v2 + 2 v3 + v4) / 6 into S's row dq and v_next = v +
    h (a1 + 2 a2 + 2 a3 + a4) / 6."""
    n = v_next.shape[0]
    for i in range(n):
        S[8, i] = h * (S[0, i] + 2.0 * S[1, i] + 2.0 * S[2, i] + S[3, i]) / 6.0
        v_next[i] = S[0, i] + h * (S[4, i] + 2.0 * S[5, i] + 2.0 * S[6, i] + a4[i]) / 6.0


@njit(cache=True, error_model="numpy")
def all_finite(x, y):
    """Whether every entry of the float vectors x and y is finite (no NaN, no +-inf).

    x_i * 0 is 0 for a finite x_i and NaN otherwise, so the sum is 0 exactly when all are.
    """
    s = 0.0
    for i in range(x.shape[0]):
        s += x[i] * 0.0
    for i in range(y.shape[0]):
        s += y[i] * 0.0
    return s == 0.0


@njit(cache=True, error_model="numpy")
def max_abs(x):
    """max |x_i| (NaN if some x_i is NaN, as numpy's), 0 for an empty x."""
    out = 0.0
    for i in range(x.shape[0]):
        a = abs(x[i])
        if a > out or a != a:
            out = a
            if a != a:
                return a
    return out


@njit(cache=True, error_model="numpy")
def fold_tick(acc, t, settle_time, e, tau, tau_e, leakage, sigma_min):
    """Fold one control tick into the running metrics ``acc`` (8,), in place.

    acc = (ticks, sum |e|^2, max |e| after settle_time, last |e|, max |tau_i|, max |tau_e_i|,
    max leakage, min sigma_min). Returns max |tau_i| of this tick (NaN if tau is not finite,
    which then also stays out of the maximum).
    """
    s = 0.0
    for i in range(e.shape[0]):
        s += e[i] * e[i]
    error = s**0.5
    max_tau = max_abs(tau)
    max_tau_e = max_abs(tau_e)
    acc[0] += 1.0
    acc[1] += s
    if t >= settle_time and error > acc[2]:
        acc[2] = error
    acc[3] = error
    if max_tau > acc[4]:
        acc[4] = max_tau
    if max_tau_e > acc[5]:
        acc[5] = max_tau_e
    if leakage > acc[6]:
        acc[6] = leakage
    if sigma_min < acc[7]:
        acc[7] = sigma_min
    return max_tau
