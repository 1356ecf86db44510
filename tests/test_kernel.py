"""The compiled step (vffnull.kernel) against the plain numpy oracle (no timing here).

- ``Controller.step`` (the compiled decomposition and law) and the oracle
  :class:`vffnull.bench.naive.NaiveController` give the same decomposition, torque and
  leakage to round-off, on the three test robots (r = 2, 4 and the spatial chain), over
  consecutive steps (both transporting their own basis);
- the Jacobi polar factor (r >= 3) and the Cholesky inverse (m >= 4) match numpy's;
- the small compiled helpers (RK4's stages, finiteness, max |x|) match numpy.
"""

from __future__ import annotations

import zlib

import numpy as np
import pinocchio as pin
import pytest

from vffnull.bench.naive import NaiveController
from vffnull.control.controller import Controller
from vffnull.control.gains import Gains
from vffnull.kernel import all_finite, max_abs, rk4_combine, rk4_stage
from vffnull.kernel.polar import _polar
from vffnull.kernel.spd import _spd_inv
from vffnull.model.robot import Robot

RTOL = 1e-10


def rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b)) / max(float(np.max(np.abs(b))), 1e-300))


@pytest.mark.parametrize("name", ["planar", "panda", "spatial"])
def test_compiled_step_equals_the_oracle(name: str, request, draw_states) -> None:
    robot: Robot = request.getfixturevalue(name)
    rng = np.random.default_rng(zlib.crc32(f"kernel-{name}".encode()))
    m, n = robot.task.dim, robot.nv
    gains = Gains.from_values(m, n, Ks=8.0, Kp=30.0, K_theta=10.0, Kv=2.0)
    for state in draw_states(robot, 6, f"kernel-{name}"):
        q_rest = pin.integrate(robot.model, state.q, 0.3 * rng.standard_normal(n))
        c = Controller(robot, gains, q_rest)
        oracle = NaiveController(robot, gains, q_rest)
        x_r, dx_r, ddx_r, f_hat = (rng.standard_normal(m) for _ in range(4))
        q, v = state.q, state.v
        for _ in range(3):  # consecutive steps: each transports its own basis
            step = c.step(q, v, x_r, dx_r, ddx_r, f_hat=f_hat)
            want = oracle.step(q, v, x_r, dx_r, ddx_r, f_hat=f_hat)
            dec = step.decomposition
            for key in ("J_N", "dJ_N", "Lambda", "J_sharp", "Xi", "J_N_sharp", "dJ_N_sharp"):
                assert rel(getattr(dec, key), getattr(want, key)) < RTOL, key
            assert rel(dec.mu_e, want.mu_e) < RTOL
            assert rel(dec.theta, want.theta) < RTOL
            assert dec.sigma_min == pytest.approx(want.sigma_min, rel=1e-10)
            assert rel(step.tau, want.tau) < RTOL
            leak = step.terms.J @ step.terms.Minv @ step.torque.tau_null
            assert step.leakage == pytest.approx(float(np.linalg.norm(leak)), rel=1e-6, abs=1e-9)
            q = pin.integrate(robot.model, q, 1e-3 * v)
            v = v + 1e-3 * rng.standard_normal(n)


def test_jacobi_polar_and_cholesky_inverse() -> None:
    rng = np.random.default_rng(11)
    for r in (1, 2, 3, 4, 5):
        for scale in (1.0, 1e-6):
            Q = np.linalg.qr(rng.standard_normal((8, r)))[0]
            A = Q + scale * rng.standard_normal((8, r))
            w, V = np.linalg.eigh(A.T @ A)
            out = np.empty_like(A)
            assert _polar(A, out)
            assert rel(out, A @ (V / np.sqrt(w)) @ V.T) < 1e-12
    for m in (1, 2, 3, 4, 6):
        J = rng.standard_normal((m, m + 2))
        S = J @ J.T
        out = np.empty((m, m))
        assert _spd_inv(S, out)
        assert rel(out, np.linalg.inv(S)) < 1e-11
    assert not _spd_inv(-np.eye(4), np.empty((4, 4)))


def test_small_helpers() -> None:
    rng = np.random.default_rng(12)
    v, a1, a2, a3, a4 = (rng.standard_normal(5) for _ in range(5))
    S, vn, h = np.full((9, 5), np.nan), np.empty(5), 1e-3
    rk4_stage(S, v, a1, 1, 0.5 * h)
    assert np.array_equal(S[0], v) and np.array_equal(S[4], a1)
    assert np.array_equal(S[8], 0.5 * h * v) and np.array_equal(S[1], v + 0.5 * h * a1)
    rk4_stage(S, v, a2, 2, 0.5 * h)
    assert np.array_equal(S[8], 0.5 * h * S[1]) and np.array_equal(S[2], v + 0.5 * h * a2)
    rk4_stage(S, v, a3, 3, h)
    assert np.array_equal(S[8], h * S[2]) and np.array_equal(S[3], v + h * a3)
    v2, v3, v4 = S[1].copy(), S[2].copy(), S[3].copy()
    rk4_combine(S, a4, h, vn)
    assert rel(S[8], h * (v + 2.0 * v2 + 2.0 * v3 + v4) / 6.0) < 1e-15
    assert rel(vn, v + h * (a1 + 2.0 * a2 + 2.0 * a3 + a4) / 6.0) < 1e-15
    x = rng.standard_normal(7)
    assert all_finite(x, v) and all_finite(np.array([1e308, -1e308]), np.zeros(0))
    for bad in (np.nan, np.inf, -np.inf):
        y = x.copy()
        y[3] = bad
        assert not all_finite(y, v) and not all_finite(v, y)
    assert max_abs(x) == np.abs(x).max()


def test_running_metrics_fold_like_numpy() -> None:
    """RunningMetrics (one compiled fold a tick) against the plain formulas over 50 ticks."""
    from vffnull.sim.metrics import RunningMetrics

    rng = np.random.default_rng(13)
    ticks = [
        (0.1 * k, rng.standard_normal(3), rng.standard_normal(7), rng.standard_normal(7))
        for k in range(50)
    ]
    acc = RunningMetrics(settle_time=2.0, n_links=0)
    for k, (t, e, tau, tau_e) in enumerate(ticks):
        assert acc.fold(t, e, tau, tau_e, 1e-3 * k, 1.0 / (k + 1)) == np.abs(tau).max()
    out = acc.finish()
    errors = np.array([np.linalg.norm(e) for _, e, _, _ in ticks])
    assert out.ticks == 50
    assert out.sum_sq_error == pytest.approx(float(np.sum(errors**2)), rel=1e-14)
    assert out.max_error_after_settle == errors[20:].max()
    assert out.final_error == errors[-1]
    assert out.max_abs_torque == max(np.abs(tau).max() for _, _, tau, _ in ticks)
    assert out.max_abs_field_torque == max(np.abs(te).max() for _, _, _, te in ticks)
    assert out.max_leakage == pytest.approx(0.049) and out.min_sigma == pytest.approx(0.02)
    assert np.isnan(RunningMetrics(5.0, 0).finish().max_error_after_settle)  # never settled
    bad = np.array([1.0, np.nan, 0.0])
    assert np.isnan(acc.fold(6.0, ticks[0][1], bad, bad, 0.0, 1.0))
    assert acc.finish().max_abs_torque == out.max_abs_torque  # NaN stays out of the maximum


@pytest.mark.parametrize("name", ["planar", "panda"])
def test_fused_step_is_the_two_kernels_bit_for_bit(name: str, request, draw_states) -> None:
    """PaperLaw.decompose_and_torque (one compiled call) against compute_decomposition then
    PaperLaw.torque, on regular and damped states; a non-finite task input is refused."""
    from vffnull.control import PaperLaw
    from vffnull.dynamics import (
        NullSpaceBasis,
        SingularityPolicy,
        TermsComputer,
        compute_decomposition,
    )
    from vffnull.errors import StateError

    robot: Robot = request.getfixturevalue(name)
    m, n = robot.task.dim, robot.nv
    gains = Gains.from_values(m, n, Ks=8.0, Kp=30.0, K_theta=10.0, Kv=2.0)
    law, tc = PaperLaw(), TermsComputer(robot)
    rng = np.random.default_rng(21)
    damped = 0
    for k, state in enumerate(draw_states(robot, 8, f"fused-{name}")):
        # every other state with a threshold above sigma_min: the damped path
        policy = SingularityPolicy(threshold=10.0 if k % 2 else 1e-2)
        terms = tc.compute(state.q, state.v)
        task = rng.standard_normal((4, m))
        tau_in = rng.standard_normal((2, n))
        a, b = NullSpaceBasis(terms.J), NullSpaceBasis(terms.J)
        dec, torque = law.decompose_and_torque(terms, a, policy, task, tau_in, gains, ("x", "y"))
        dec2 = compute_decomposition(terms, b, policy, advance=False)
        torque2 = law.torque(terms, dec2, task, tau_in, gains, ("x", "y"))
        assert np.array_equal(dec.packed, dec2.packed)
        assert np.array_equal(torque.packed, torque2.packed)
        assert np.array_equal(a.staged, b.staged)
        damped += dec.damping2 > 0.0
        bad = task.copy()
        bad[1, 0] = np.nan
        with pytest.raises(StateError):
            law.decompose_and_torque(terms, a, policy, bad, tau_in, gains, ("x", "y"))
    assert damped == 4


def test_fold_step_is_fold_and_fold_limits() -> None:
    """The simulator's one-call fold leaves the same accumulators as the two folds."""
    from vffnull.sim.metrics import RunningMetrics

    rng = np.random.default_rng(31)

    class Limits:
        names = ("j0", "j2")
        idx_q = np.array([0, 2], dtype=np.int64)
        lower = np.array([-0.5, -1.0])
        upper = np.array([0.5, 1.0])

    efforts = np.array([10.0, np.inf, 5.0])
    kw = {"joint_limits": Limits(), "efforts": efforts, "period": 1e-3}
    one, two = RunningMetrics(0.01, 0, **kw), RunningMetrics(0.01, 0, **kw)  # type: ignore[arg-type]
    for k in range(30):
        t, e, tau, tau_e, q = 1e-3 * k, *(rng.standard_normal(s) for s in (2, 3, 3, 3))
        a = one.fold_step(t, e, tau, tau_e, 1e-3 * k, 0.5, q, None)
        b = two.fold(t, e, tau, tau_e, 1e-3 * k, 0.5)
        two.fold_limits(q, tau, None)
        assert a == b
    import dataclasses

    for f in dataclasses.fields(one.finish()):
        np.testing.assert_equal(getattr(one.finish(), f.name), getattr(two.finish(), f.name))
    assert one.finish().joint_limit_worst_joint in ("j0", "j2")
