"""Compiled parts of the force field: its force law, the pairs with a force, their torque.

:func:`force_magnitude` is the one statement of the field's force law (eq. 28 corrected and
saturated; :mod:`vffnull.field.law` documents it and wraps it for Python): the step's pair
selection (:func:`select_pairs`) calls it, and so does
:meth:`vffnull.field.FieldParams.force_magnitude`.

A *group* is one (link i, obstacle o) pair, g = i O + o; its entries are the distances of the
link's collision objects to the obstacle (consecutive coal pairs).
"""

from __future__ import annotations

from numba import njit

__all__ = [
    "FIELD_ACTIVE",
    "FIELD_BOUND",
    "FIELD_EXACT",
    "LAW_CONSTANTS",
    "field_forces",
    "fold_clearance",
    "force_magnitude",
    "select_pairs",
    "unsaturated_magnitude",
]

#: the field's constants as the compiled law takes them: a float64 array in this order;
#: f_sat is the saturated force [N], exact 1.0 for the exact gradient and 0.0 for the printed
#: law, enabled 1.0 or 0.0
LAW_CONSTANTS = ("gamma", "eta0", "eta_min", "f_sat", "exact", "enabled")

#: group states (see :class:`vffnull.field.FieldResult`)
FIELD_ACTIVE = 0
FIELD_EXACT = 1
FIELD_BOUND = 2


@njit(cache=True, error_model="numpy")
def unsaturated_magnitude(eta, consts):
    """The law's force magnitude [N] at distance eta [m] before saturation and cut-off.

    gamma (1/eta - 1/eta0) / eta^2 with the exact gradient (eq. 28 corrected, = -dU/deta), or
    the paper's printed gamma (1/eta - 1/eta0) with ``exact`` 0.

    Args:
        eta: Distance [m], > 0.
        consts: The field's constants, (6,) in the order of :data:`LAW_CONSTANTS`.
    """
    gain = consts[0] * (1.0 / eta - 1.0 / consts[1])
    if consts[4] != 0.0:
        return gain / (eta * eta)
    return gain


@njit(cache=True, error_model="numpy")
def force_magnitude(eta, consts):
    """The field's force magnitude |f| [N] at distance eta [m]: the law, stated once.

    0 beyond eta0 (and at it: the unsaturated law vanishes there) or with the field disabled,
    f_sat at and below eta_min (also in penetration, eta <= 0), else
    :func:`unsaturated_magnitude` capped at f_sat (the paper's maximum repulsive force: an
    f_max below the law's force at eta_min caps the law above eta_min too).

    Args:
        eta: Distance [m] (negative in penetration).
        consts: The field's constants, (6,) in the order of :data:`LAW_CONSTANTS`.
    """
    if consts[5] == 0.0 or eta > consts[1]:
        return 0.0
    if eta <= consts[2]:
        return consts[3]
    # f_sat is the largest force: an f_max below the law's force at eta_min caps it above
    # eta_min too (else the force would drop from the law's down to f_max as the link nears)
    return min(unsaturated_magnitude(eta, consts), consts[3])


@njit(cache=True, error_model="numpy")
def select_pairs(ds, ptr, simple, params, mode, best, best_k, state, active, mags):
    """Each group's distance, and the groups whose force the step needs.

    Args:
        ds: Distances of the coal pairs [m], (P,).
        ptr: Group g's pairs are ``ptr[g] : ptr[g + 1]``, (G + 1,) int.
        simple: Groups whose pairs were all computed (no hull-bounded mesh), (G,) bool; the
            others' ``best``, ``best_k`` and ``state`` are set by the caller beforehand.
        params: The field's constants, (6,) in the order of :data:`LAW_CONSTANTS`.
        mode: 0: every group is active (no deferral); 1: groups with an exact distance
            <= eta0; 2: none (the field is disabled).
        best: Output: the group's smallest distance [m], (G,).
        best_k: Output: its pair, (G,) int.
        state: Output: FIELD_EXACT for simple groups, then FIELD_ACTIVE for the active ones.
        active: Output: the active groups, in order (its first k entries), (G,) int.
        mags: Output: their force magnitudes |f| [N] (first k entries), (G,).

    Returns:
        k, the number of active groups.

    The magnitudes are :func:`force_magnitude`'s.
    """
    eta0 = params[1]
    k = 0
    for g in range(simple.shape[0]):
        if simple[g]:
            j0 = ptr[g]
            d = ds[j0]
            for j in range(j0 + 1, ptr[g + 1]):
                if ds[j] < d:
                    d = ds[j]
                    j0 = j
            best[g] = d
            best_k[g] = j0
            state[g] = FIELD_EXACT
        if mode == 0 or (mode == 1 and state[g] != FIELD_BOUND and best[g] <= eta0):
            state[g] = FIELD_ACTIVE
            active[k] = g
            mags[k] = force_magnitude(best[g], params)
            k += 1
    return k


@njit(cache=True, error_model="numpy")
def field_forces(Jw, support_t, n_obstacles, k, active, best, witnesses, mags, tau):
    """The joint torque tau = sum_j J_j^T f_j of the k active groups' forces (eq. 29).

    Args:
        Jw: World-frame joint Jacobian (6, n) (``data.J``).
        support_t: 0/1 masks of the joints that move each link, (L, n).
        n_obstacles: O (group g is link g // O).
        k: The number of active groups.
        active: The active groups (first k entries), (>= k,) int.
        best: Distances of all groups [m], (G,).
        witnesses: For the active groups, in order: their witness points on the links [m]
            (world frame), on the obstacles, and coal's unit normals (link towards obstacle),
            (3, k, 3); the normals are negated in place, so that they point from the obstacle
            to the link.
        mags: Their force magnitudes [N] (first k entries), (>= k,) (from
            :func:`select_pairs`).
        tau: Output [N m], (n,), zero on entry.

    Returns:
        The number of active pairs in contact (eta <= 0) with a force.

    f_j = |f_j| n_j; each link's wrenches [f; p x f] are summed, then
    tau = sum_i support_i * (Jw^T w_i).
    """
    L, n = support_t.shape
    wrench = [0.0] * (6 * L)
    used = [False] * L
    contacts = 0
    for j in range(k):
        for c in range(3):
            witnesses[2, j, c] = -witnesses[2, j, c]
        mag = mags[j]
        if mag == 0.0:
            continue
        g = active[j]
        if best[g] <= 0.0:
            contacts += 1
        f0 = mag * witnesses[2, j, 0]
        f1 = mag * witnesses[2, j, 1]
        f2 = mag * witnesses[2, j, 2]
        x = witnesses[0, j, 0]
        y = witnesses[0, j, 1]
        z = witnesses[0, j, 2]
        i = g // n_obstacles
        b = 6 * i
        used[i] = True
        wrench[b] += f0
        wrench[b + 1] += f1
        wrench[b + 2] += f2
        wrench[b + 3] += y * f2 - z * f1
        wrench[b + 4] += z * f0 - x * f2
        wrench[b + 5] += x * f1 - y * f0
    for i in range(L):
        if not used[i]:
            continue
        b = 6 * i
        for jj in range(n):
            if support_t[i, jj] != 0.0:
                t = 0.0
                for c in range(6):
                    t += Jw[c, jj] * wrench[b + c]
                tau[jj] += t
    return contacts


@njit(cache=True, error_model="numpy")
def fold_clearance(best, state, n_obstacles, mins):
    """mins[i] = min(mins[i], clearance of link i) for links whose pairs are all exact.

    Args:
        best: Distances (or, with state FIELD_BOUND, lower bounds) of the groups [m], (L O,).
        state: The groups' states, (L O,).
        n_obstacles: O.
        mins: Running minima [m], (L,), updated in place.

    Returns:
        The number of links left out: a bounded pair's bound is below their running minimum,
        so only their exact distance can tell (the caller computes it).
    """
    left = 0
    for i in range(mins.shape[0]):
        low = mins[i]
        bounded = False
        for g in range(i * n_obstacles, (i + 1) * n_obstacles):
            if best[g] < low:
                low = best[g]
                if state[g] == FIELD_BOUND:
                    bounded = True
        if bounded:
            left += 1
        else:
            mins[i] = low
    return left
