"""The decomposition, checked against docs/maths.md's "What the tests check" 1-4.

On 20 seeded random states of each test robot (planar arm, Panda, spatial chain):

1. J J_N = 0, J_N^T J_N = I, J_e J_e^-1 = I, J# J + J_N J_N# = I, and the off-diagonal blocks
   of J_e^-T M J_e^-1 vanish;
2. dJ, dM = C + C^T, dJ_N and d(J_N#)/dt agree with central finite differences along v
   (``pin.integrate``; J_N(q') is the basis projected to q' by the decomposition's transport
   step, the map whose derivative dJ_N is);
3. the extended dynamics hold with dv from ABA, and the paper's printed eq. 14 fails them;
4. mu12 = -mu21^T and dLambda_e/dt - 2 mu_e is skew-symmetric.

Then: the transported basis along a path of the planar arm through q4 = 0 (smooth, where a
fixed column split is singular), and the singularity policy at the stretched planar arm.

The residual functions are plain functions of (robot, q, v, tau) so that
``scripts/residuals.py`` prints the same numbers; the tests record the largest residual of each
check in :data:`RESIDUALS` and the end of the test run reports them (tests/conftest.py).
"""

from __future__ import annotations

import itertools
import re
from collections.abc import Callable, Iterable
from typing import Any

import numpy as np
import pinocchio as pin
import pytest
import scipy.linalg as sla

from vffnull.dynamics.decomposition import Decomposition, SingularityPolicy, compute_decomposition
from vffnull.dynamics.nullspace import NullSpaceBasis
from vffnull.dynamics.terms import Terms, TermsComputer
from vffnull.errors import SingularityError, StateError
from vffnull.kernel import DECOMPOSITION_PARTS
from vffnull.model.robot import Robot

N_STATES = 20
H = 1e-6  # finite-difference step along v [s]

# check -> (kind, bound): "max" checks assert residual < bound, "min" checks assert > bound
CHECKS: dict[str, tuple[str, float]] = {
    "J J_N = 0": ("max", 1e-10),
    "J_N^T J_N = I": ("max", 1e-10),
    "J_e J_e^-1 = I": ("max", 1e-10),
    "J# J + J_N J_N# = I": ("max", 1e-10),
    "Lambda_e off-diagonal": ("max", 1e-10),
    "dJ vs FD": ("max", 1e-6),
    "dM = C + C^T vs FD": ("max", 1e-6),
    "dJ_N vs FD": ("max", 1e-6),
    "d(J_N#)/dt vs FD": ("max", 1e-6),
    "extended dynamics": ("max", 1e-9),
    "eq. 14 as printed (smallest)": ("min", 1e-3),
    "mu12 = -mu21^T": ("max", 1e-10),
    "dLambda_e - 2 mu_e skew": ("max", 1e-6),
}
PATH_CHECKS: dict[str, tuple[str, float]] = {
    "path: J J_N = 0": ("max", 1e-10),
    "path: J_N^T J_N = I": ("max", 1e-10),
    "path: max|step J_N|/dt / max|dJ_N|": ("max", 1.5),
    "path: dJ_N vs stepped FD": ("max", 1e-4),
}

# check -> robot -> largest (or, for "min" checks, smallest) residual seen by the tests
RESIDUALS: dict[str, dict[str, float]] = {}


def record(check: str, robot: str, value: float) -> None:
    """Keep the worst residual of ``check`` on ``robot`` (largest, or smallest for "min")."""
    kind = {**CHECKS, **PATH_CHECKS}[check][0]
    row = RESIDUALS.setdefault(check, {})
    old = row.get(robot)
    worse = max if kind == "max" else min
    row[robot] = value if old is None else worse(old, value)


def amax(a: np.ndarray) -> float:
    """Largest absolute entry."""
    return float(np.max(np.abs(a)))


def rel(a: np.ndarray, b: np.ndarray) -> float:
    """max|a - b| / max|b| (with a floor of 1e-300 on the denominator)."""
    return amax(a - b) / max(amax(b), 1e-300)


def decompose(robot: Robot, q: np.ndarray, v: np.ndarray) -> tuple[Terms, Decomposition]:
    """Terms and decomposition at (q, v), from a fresh orthonormal basis of ker J."""
    terms = TermsComputer(robot).compute(q, v)
    dec = compute_decomposition(terms, NullSpaceBasis(terms.J))
    assert dec.damping2 == 0.0, "random states must be away from singularities"
    return terms, dec


def shifted(robot: Robot, q: np.ndarray, v: np.ndarray, h: float) -> tuple[Terms, Terms]:
    """Terms at integrate(q, +h v) and integrate(q, -h v)."""
    tc = TermsComputer(robot)
    plus = tc.compute(pin.integrate(robot.model, q, h * v), v)
    minus = tc.compute(pin.integrate(robot.model, q, -h * v), v)
    return plus, minus


def projected_basis(terms: Terms, J_N: np.ndarray) -> np.ndarray:
    """J_N(q'): ``J_N`` projected onto ker J(q') and re-orthonormalised."""
    return compute_decomposition(terms, NullSpaceBasis(terms.J, J_N), advance=False).J_N


def null_sharp(M: np.ndarray, J_N: np.ndarray) -> np.ndarray:
    """J_N# = (J_N^T M J_N)^-1 J_N^T M."""
    return np.linalg.solve(J_N.T @ M @ J_N, J_N.T @ M)


def extended_inertia(terms: Terms, J_N: np.ndarray) -> np.ndarray:
    """diag(Lambda, Xi) = diag((J M^-1 J^T)^-1, J_N^T M J_N)."""
    Lambda = np.linalg.inv(terms.J @ terms.Minv @ terms.J.T)
    return sla.block_diag(Lambda, J_N.T @ terms.M @ J_N)


# --- check 1 -------------------------------------------------------------------------------


def identities(terms: Terms, dec: Decomposition) -> dict[str, float]:
    """Check 1 for given terms and decomposition (all relative or unitless)."""
    n, m = dec.J_e.shape[0], dec.m
    Lambda_e = dec.J_e_inv.T @ terms.M @ dec.J_e_inv
    off = max(amax(Lambda_e[:m, m:]), amax(Lambda_e[m:, :m]))
    return {
        "J J_N = 0": amax(terms.J @ dec.J_N) / amax(terms.J),
        "J_N^T J_N = I": amax(dec.J_N.T @ dec.J_N - np.eye(n - m)),
        "J_e J_e^-1 = I": amax(dec.J_e @ dec.J_e_inv - np.eye(n)),
        "J# J + J_N J_N# = I": amax(dec.J_sharp @ terms.J + dec.J_N @ dec.J_N_sharp - np.eye(n)),
        "Lambda_e off-diagonal": off / amax(Lambda_e),
    }


def identity_residuals(robot: Robot, q: np.ndarray, v: np.ndarray) -> dict[str, float]:
    """Check 1: the algebraic identities of the decomposition at (q, v)."""
    return identities(*decompose(robot, q, v))


# --- check 2 -------------------------------------------------------------------------------


def derivative_residuals(
    robot: Robot, q: np.ndarray, v: np.ndarray, h: float = H
) -> dict[str, float]:
    """Check 2: dJ, dM, dJ_N, d(J_N#)/dt against central differences along v."""
    terms, dec = decompose(robot, q, v)
    plus, minus = shifted(robot, q, v, h)
    JN_p, JN_m = projected_basis(plus, dec.J_N), projected_basis(minus, dec.J_N)
    fd_sharp = (null_sharp(plus.M, JN_p) - null_sharp(minus.M, JN_m)) / (2 * h)
    return {
        "dJ vs FD": rel((plus.J - minus.J) / (2 * h), terms.dJ),
        "dM = C + C^T vs FD": rel((plus.M - minus.M) / (2 * h), terms.C + terms.C.T),
        "dJ_N vs FD": rel((JN_p - JN_m) / (2 * h), dec.dJ_N),
        "d(J_N#)/dt vs FD": rel(fd_sharp, dec.dJ_N_sharp),
    }


# --- check 3 -------------------------------------------------------------------------------


def dynamics_residual(
    terms: Terms, dec: Decomposition, dv: np.ndarray, tau: np.ndarray, coupling: np.ndarray
) -> float:
    """Relative residual of Lambda_e (J_e dv + dJ_e v) + coupling J_e v + J_e^-T g = J_e^-T tau.

    Normalised by the largest of the four terms (infinity norms).
    """
    JeiT = dec.J_e_inv.T
    x_e = dec.J_e @ terms.v
    terms_ = (
        dec.Lambda_e @ (dec.J_e @ dv + dec.dJ_e @ terms.v),
        coupling @ x_e,
        JeiT @ terms.g,
        -JeiT @ tau,
    )
    residual = np.sum(terms_, axis=0)
    return amax(residual) / max(amax(t) for t in terms_)


def dynamics_residuals(
    robot: Robot, q: np.ndarray, v: np.ndarray, tau: np.ndarray
) -> dict[str, float]:
    """Check 3: the extended dynamics with dv = ABA(q, v, tau); the paper's eq. 14 in place of
    mu_e (J_e^-T dJ_e J_e^-1, no C) must fail."""
    terms, dec = decompose(robot, q, v)
    dv = pin.aba(robot.model, robot.model.createData(), q, v, tau)
    printed_eq14 = dec.J_e_inv.T @ dec.dJ_e @ dec.J_e_inv
    return {
        "extended dynamics": dynamics_residual(terms, dec, dv, tau, dec.mu_e),
        "eq. 14 as printed (smallest)": dynamics_residual(terms, dec, dv, tau, printed_eq14),
    }


# --- check 4 -------------------------------------------------------------------------------


def structure_residuals(
    robot: Robot, q: np.ndarray, v: np.ndarray, h: float = H
) -> dict[str, float]:
    """Check 4: mu12 = -mu21^T; dLambda_e/dt - 2 mu_e skew (dLambda_e by central differences
    of diag(Lambda, Xi) with the projected basis)."""
    _, dec = decompose(robot, q, v)
    plus, minus = shifted(robot, q, v, h)
    dLambda_e = (
        extended_inertia(plus, projected_basis(plus, dec.J_N))
        - extended_inertia(minus, projected_basis(minus, dec.J_N))
    ) / (2 * h)
    S = dLambda_e - 2 * dec.mu_e
    return {
        "mu12 = -mu21^T": amax(dec.mu12 + dec.mu21.T) / amax(dec.mu_e),
        "dLambda_e - 2 mu_e skew": amax(S + S.T) / max(amax(dLambda_e), amax(2 * dec.mu_e)),
    }


def state_residuals(
    robot: Robot, q: np.ndarray, v: np.ndarray, tau: np.ndarray
) -> dict[str, float]:
    """All the residuals of checks 1-4 at one state."""
    return {
        **identity_residuals(robot, q, v),
        **derivative_residuals(robot, q, v),
        **dynamics_residuals(robot, q, v, tau),
        **structure_residuals(robot, q, v),
    }


# --- the basis along a path through q4 = 0 of the planar arm ---------------------------------

PATH_QA = (0.4, 0.9, -0.7, -0.3)
PATH_QB = (0.6, 0.7, -0.5, 0.3)
PATH_STEPS = 1000


def planar_path(
    robot: Robot, steps: int = PATH_STEPS
) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[Terms], float]:
    """Step the basis along q(t) = integrate(q_a, t v), v = difference(q_a, q_b), t in [0, 1].

    Returns:
        t (steps + 1,), J_N (steps + 1, n, r), dJ_N (steps + 1, n, r), the terms of each step,
        and the step dt.
    """
    model = robot.model
    q_a, q_b = robot.configuration(PATH_QA), robot.configuration(PATH_QB)
    v = pin.difference(model, q_a, q_b)
    tc = TermsComputer(robot)
    t = np.linspace(0.0, 1.0, steps + 1)
    all_terms = [tc.compute(pin.integrate(model, q_a, tk * v), v) for tk in t]
    basis = NullSpaceBasis(all_terms[0].J)
    J_N, dJ_N = [], []
    for terms in all_terms:
        dec = compute_decomposition(terms, basis, advance=True)
        assert dec.damping2 == 0.0
        J_N.append(dec.J_N)
        dJ_N.append(dec.dJ_N)
    return t, np.array(J_N), np.array(dJ_N), all_terms, float(t[1] - t[0])


def path_residuals(robot: Robot, steps: int = PATH_STEPS) -> dict[str, float]:
    """Smoothness of the stepped basis along :func:`planar_path`."""
    _, J_N, dJ_N, all_terms, dt = planar_path(robot, steps)
    r = J_N.shape[2]
    scale = amax(dJ_N)
    step = np.abs(np.diff(J_N, axis=0)).max(axis=(1, 2)) / dt
    fd = (J_N[2:] - J_N[:-2]) / (2 * dt)
    return {
        "path: J J_N = 0": max(
            amax(tm.J @ jn) / amax(tm.J) for tm, jn in zip(all_terms, J_N, strict=True)
        ),
        "path: J_N^T J_N = I": max(amax(jn.T @ jn - np.eye(r)) for jn in J_N),
        "path: max|step J_N|/dt / max|dJ_N|": float(step.max()) / scale,
        "path: dJ_N vs stepped FD": amax(fd - dJ_N[1:-1]) / scale,
    }


def residual_table(
    results: dict[str, dict[str, float]], robots: Iterable[str], checks: Iterable[str]
) -> str:
    """A plain-text table: one row per check, one column per robot."""
    robots = list(robots)
    rows = [["check", *robots, "bound"]]
    bounds = {**CHECKS, **PATH_CHECKS}
    for check in checks:
        kind, bound = bounds[check]
        values = [results.get(check, {}).get(r) for r in robots]
        cells = ["-" if x is None else f"{x:.2e}" for x in values]
        rows.append([check, *cells, ("< " if kind == "max" else "> ") + f"{bound:g}"])
    widths = [max(len(row[k]) for row in rows) for k in range(len(rows[0]))]
    lines = [
        "  ".join(c.ljust(w) for c, w in zip(row, widths, strict=True)).rstrip() for row in rows
    ]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


# --- tests -----------------------------------------------------------------------------------

_STATE_CACHE: dict[str, list[Any]] = {}


def states_of(case: Any, draw_states: Callable[..., list[Any]]) -> list[Any]:
    """The N_STATES seeded states of a robot case (drawn once per session)."""
    if case.name not in _STATE_CACHE:
        _STATE_CACHE[case.name] = draw_states(case.robot, N_STATES, case.name)
    return _STATE_CACHE[case.name]


def assert_checks(robot_name: str, per_state: list[dict[str, float]]) -> None:
    """Record the worst residual of each check and assert its bound."""
    failures = []
    for check in per_state[0]:
        kind, bound = {**CHECKS, **PATH_CHECKS}[check]
        values = [res[check] for res in per_state]
        for value in values:
            record(check, robot_name, value)
        worst = max(values) if kind == "max" else min(values)
        ok = worst < bound if kind == "max" else worst > bound
        if not ok:
            failures.append(f"{check}: worst {worst:.3e} (bound {bound:g})")
    assert not failures, f"{robot_name}: " + "; ".join(failures)


def test_check1_identities(robot_case, draw_states) -> None:
    states = states_of(robot_case, draw_states)
    assert len(states) >= 20
    assert_checks(robot_case.name, [identity_residuals(robot_case.robot, s.q, s.v) for s in states])


def test_check2_derivatives_against_finite_differences(robot_case, draw_states) -> None:
    states = states_of(robot_case, draw_states)
    assert_checks(
        robot_case.name, [derivative_residuals(robot_case.robot, s.q, s.v) for s in states]
    )


def test_check3_extended_dynamics_and_printed_eq14_fails(robot_case, draw_states) -> None:
    states = states_of(robot_case, draw_states)
    assert_checks(
        robot_case.name,
        [dynamics_residuals(robot_case.robot, s.q, s.v, s.tau) for s in states],
    )


def test_check3_fails_with_a_wrong_coupling(robot_case, draw_states) -> None:
    """The residual is sensitive: dropping the C term of mu_e alone breaks it too."""
    s = states_of(robot_case, draw_states)[0]
    robot = robot_case.robot
    terms, dec = decompose(robot, s.q, s.v)
    dv = pin.aba(robot.model, robot.model.createData(), s.q, s.v, s.tau)
    no_c = -dec.J_e_inv.T @ terms.M @ dec.J_e_inv @ dec.dJ_e @ dec.J_e_inv
    assert dynamics_residual(terms, dec, dv, s.tau, dec.mu_e) < 1e-9
    assert dynamics_residual(terms, dec, dv, s.tau, no_c) > 1e-3


def test_check4_skew_symmetry(robot_case, draw_states) -> None:
    states = states_of(robot_case, draw_states)
    assert_checks(
        robot_case.name, [structure_residuals(robot_case.robot, s.q, s.v) for s in states]
    )


def test_basis_is_smooth_through_q4_zero(planar) -> None:
    _, J_N, dJ_N, all_terms, dt = planar_path(planar)
    q4 = np.array([tm.q[3] for tm in all_terms])
    assert q4[0] == pytest.approx(-0.3) and q4[-1] == pytest.approx(0.3)
    assert_checks("planar", [path_residuals(planar)])
    # halving the step halves the change per step: O(step), no jump anywhere
    _, J_N2, _, _, dt2 = planar_path(planar, 2 * PATH_STEPS)
    step1 = np.abs(np.diff(J_N, axis=0)).max()
    step2 = np.abs(np.diff(J_N2, axis=0)).max()
    assert step2 == pytest.approx(step1 * dt2 / dt, rel=0.05)
    assert step1 < 2 * amax(dJ_N) * dt


def minimal_basis(J: np.ndarray, a_cols: tuple[int, ...]) -> np.ndarray:
    """The minimal basis P [-Ja^-1 Jb; I] of the column split Ja = J[:, a_cols]."""
    n = J.shape[1]
    b_cols = [k for k in range(n) if k not in a_cols]
    J_N = np.zeros((n, len(b_cols)))
    J_N[list(a_cols)] = -np.linalg.solve(J[:, list(a_cols)], J[:, b_cols])
    J_N[b_cols] = np.eye(len(b_cols))
    return J_N


def test_fixed_split_is_singular_at_q4_zero_but_the_basis_is_not(planar) -> None:
    tc = TermsComputer(planar)
    q_mid = np.array(PATH_QA) + 0.5 * (np.array(PATH_QB) - np.array(PATH_QA))
    assert q_mid[3] == pytest.approx(0.0, abs=1e-15)
    J = tc.compute(planar.configuration(q_mid), np.zeros(4)).J
    sigma_J = np.linalg.svd(J, compute_uv=False)
    assert sigma_J[-1] > 0.1  # J has full rank there
    conds = {pair: np.linalg.cond(J[:, list(pair)]) for pair in itertools.combinations(range(4), 2)}
    singular = [pair for pair, c in conds.items() if c > 1e12]
    # joints 3 and 4 in line: their columns z x (p_tip - p_3) and z x (p_tip - p_4) are parallel
    assert singular == [(2, 3)], conds
    assert all(c < 1e3 for pair, c in conds.items() if pair != (2, 3))
    # the minimal basis of that split blows up as q4 -> 0 ...
    norms = []
    for q4 in (1e-2, 1e-4, 1e-6):
        Jq = tc.compute(planar.configuration([*q_mid[:3], q4]), np.zeros(4)).J
        J_min = minimal_basis(Jq, (2, 3))
        assert amax(Jq @ J_min) < 1e-8 * amax(J_min)
        norms.append(amax(J_min))
    assert norms[1] > 50 * norms[0] and norms[2] > 50 * norms[1] and norms[2] > 1e5
    # ... while the transported basis stays orthonormal and the extended Jacobian well-conditioned
    _, J_N, _, all_terms, _ = planar_path(planar)
    k = int(np.argmin([abs(tm.q[3]) for tm in all_terms]))
    assert abs(all_terms[k].q[3]) < 1e-12
    assert np.linalg.cond(J_N[k]) == pytest.approx(1.0, abs=1e-10)
    dec = compute_decomposition(all_terms[k], NullSpaceBasis(all_terms[k].J, J_N[k]))
    assert np.linalg.cond(dec.J_e) < 1e3


# --- singularity policy at the stretched planar arm ------------------------------------------


def sigma_min_at(tc: TermsComputer, robot: Robot, a: float) -> float:
    """Smallest singular value of J at q = (0, 0, 0, a) (a = 0: stretched along x)."""
    J = tc.compute(robot.configuration([0.0, 0.0, 0.0, a]), np.zeros(robot.nv)).J
    return float(np.linalg.svd(J, compute_uv=False)[-1])


def bend_for_sigma(tc: TermsComputer, robot: Robot, target: float) -> float:
    """The bend a of the last joint at which sigma_min(J) = target (bisection)."""
    lo, hi = 0.0, 0.5
    assert sigma_min_at(tc, robot, hi) > target
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if sigma_min_at(tc, robot, mid) < target else (lo, mid)
    return 0.5 * (lo + hi)


def test_stretched_arm_is_singular(planar) -> None:
    tc = TermsComputer(planar)
    J = tc.compute(planar.neutral(), np.zeros(4)).J
    assert amax(J[0]) < 1e-12  # the tip cannot move along x
    assert sigma_min_at(tc, planar, 0.0) < 1e-12
    with pytest.raises(SingularityError, match="rank"):
        NullSpaceBasis(J)
    # a basis carried in from a bent arm: the "raise" policy refuses the stretched arm
    basis = NullSpaceBasis(tc.compute(planar.configuration([0, 0, 0, 0.3]), np.zeros(4)).J)
    with pytest.raises(SingularityError, match="smallest singular value"):
        compute_decomposition(
            tc.compute(planar.neutral(), np.zeros(4)), basis, SingularityPolicy(mode="raise")
        )


@pytest.mark.parametrize("side", ["below", "above"])
def test_singularity_policy_raise_on_both_sides(planar, side: str) -> None:
    policy = SingularityPolicy(mode="raise")
    tc = TermsComputer(planar)
    a_star = bend_for_sigma(tc, planar, policy.threshold)
    a = a_star * (1 - 1e-3 if side == "below" else 1 + 1e-3)
    sigma = sigma_min_at(tc, planar, a)
    terms = tc.compute(planar.configuration([0.0, 0.0, 0.0, a]), np.array([0.1, -0.2, 0.3, 0.4]))
    basis = NullSpaceBasis(terms.J)
    if side == "below":
        assert sigma < policy.threshold
        with pytest.raises(SingularityError, match="threshold"):
            compute_decomposition(terms, basis, policy)
    else:
        assert sigma > policy.threshold
        dec = compute_decomposition(terms, basis, policy)
        assert dec.damping2 == 0.0 and dec.sigma_min == pytest.approx(sigma)


def decomposition_arrays(dec: Decomposition) -> dict[str, np.ndarray]:
    """Every matrix and vector of a decomposition, by name."""
    names = [p for p in DECOMPOSITION_PARTS if p != "scalars"] + ["J_e", "J_e_inv", "dJ_e"]
    out = {k: np.asarray(getattr(dec, k)) for k in names}
    out["Lambda_e"] = dec.Lambda_e
    return {k: a for k, a in out.items() if a.ndim > 0}


@pytest.mark.parametrize("where", ["stretched", "below", "above"])
def test_singularity_policy_damp(planar, where: str) -> None:
    policy = SingularityPolicy(mode="damp")
    tc = TermsComputer(planar)
    a_star = bend_for_sigma(tc, planar, policy.threshold)
    a = {"stretched": 0.0, "below": a_star * (1 - 1e-3), "above": a_star * (1 + 1e-3)}[where]
    v = np.array([0.3, -0.2, 0.5, 0.4])
    terms = tc.compute(planar.configuration([0.0, 0.0, 0.0, a]), v)
    # start the basis nearby (it cannot start at an exact singularity) and evaluate here
    start = tc.compute(planar.configuration([0.0, 0.0, 0.0, 0.3]), v)
    basis = NullSpaceBasis(start.J)
    dec = compute_decomposition(terms, basis, policy, advance=False)
    arrays = decomposition_arrays(dec)
    for name, arr in arrays.items():
        assert np.all(np.isfinite(arr)), name
        assert amax(arr) < 1e6, (name, amax(arr))
    if where == "above":
        assert dec.damping2 == 0.0
        res = identities(terms, dec)
        assert max(res.values()) < 1e-10, res
    else:
        assert dec.damping2 > 0.0
        assert dec.sigma_min < policy.threshold


def test_compute_decomposition_refuses_arguments_that_do_not_fit(
    planar: Robot, panda: Robot
) -> None:
    """The public decomposition checks what it is given before the compiled kernel, which
    reads its arrays by the task Jacobian's shape: a wrong kind, a basis of another robot or
    terms with inconsistent arrays are refused by name (the kernel would read past them)."""
    rng = np.random.default_rng(1)
    terms = TermsComputer(planar).compute(planar.random_configuration(rng), np.zeros(planar.nv))
    other = TermsComputer(panda).compute(panda.random_configuration(rng), np.zeros(panda.nv))
    cases: list[tuple[tuple[Any, ...], str]] = [
        (([1, 2], NullSpaceBasis(terms.J)), "terms must be a Terms"),
        ((terms, terms.J), "basis must be a NullSpaceBasis"),
        ((terms, NullSpaceBasis(terms.J), "raise"), "policy must be a SingularityPolicy"),
        ((other, NullSpaceBasis(terms.J)), "made for a task Jacobian of shape (2, 4)"),
        ((terms._replace(M=np.eye(3)), NullSpaceBasis(terms.J)), "terms.M has shape (3, 3)"),
        ((terms._replace(v=np.zeros(7)), NullSpaceBasis(terms.J)), "terms.v has shape (7,)"),
    ]
    for args, message in cases:
        with pytest.raises(StateError, match=re.escape(message)):
            compute_decomposition(*args)
    # what fits is decomposed as before
    dec = compute_decomposition(terms, NullSpaceBasis(terms.J))
    assert np.allclose(terms.J @ dec.J_N, 0.0, atol=1e-12)
