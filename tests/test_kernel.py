"""The compiled step (vffnull.kernel) against the numpy path it replaces (no timing here).

- ``Controller.step`` (one compiled call for the decomposition and the law) and the numpy
  functions ``compute_decomposition`` + ``compute_torque`` give the same decomposition, torque
  parts and leakage to round-off, on the three test robots (r = 2, 4 and the spatial chain);
- the Jacobi polar factor (r >= 3) and the Cholesky inverse (m >= 4) match numpy's;
- the small compiled helpers (RK4's last stage, max |x|, the wrench torque) match numpy.
"""

from __future__ import annotations

import zlib

import numpy as np
import pinocchio as pin
import pytest

from vffnull.control.controller import Controller
from vffnull.control.law_paper import Gains, compute_torque
from vffnull.dynamics.decomposition import compute_decomposition
from vffnull.dynamics.nullspace import NullSpaceBasis
from vffnull.kernel import _polar, _spd_inv, all_finite, max_abs, rk4_combine, rk4_stage
from vffnull.model.robot import Robot

RTOL = 1e-11


def rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b)) / max(float(np.max(np.abs(b))), 1e-300))


@pytest.mark.parametrize("name", ["planar", "panda", "spatial"])
def test_compiled_step_equals_numpy_path(name: str, request, draw_states) -> None:
    robot: Robot = request.getfixturevalue(name)
    rng = np.random.default_rng(zlib.crc32(f"kernel-{name}".encode()))
    m, n = robot.task.dim, robot.nv
    gains = Gains.from_values(m, n, Ks=8.0, Kp=30.0, K_theta=10.0, Kv=2.0)
    for state in draw_states(robot, 6, f"kernel-{name}"):
        q_rest = pin.integrate(robot.model, state.q, 0.3 * rng.standard_normal(n))
        c = Controller(robot, gains, q_rest)
        x_r, dx_r, ddx_r, f_hat = (rng.standard_normal(m) for _ in range(4))
        c.step(state.q, state.v, x_r, dx_r, ddx_r, f_hat=f_hat)  # starts the basis
        assert c.basis is not None
        basis = NullSpaceBasis(c.terms.compute(state.q, state.v).J)
        basis.J_N = c.basis.J_N.copy()  # the basis the next step starts from
        v = state.v + 0.01 * rng.standard_normal(n)
        step = c.step(state.q, v, x_r, dx_r, ddx_r, f_hat=f_hat)
        assert "_buf" in step.torque.__dict__  # the compiled path was taken
        terms = c.terms.compute(state.q, v)
        dec = compute_decomposition(terms, basis, c.policy)
        q_err = pin.difference(robot.model, q_rest, state.q)
        torque = compute_torque(terms, dec, gains, x_r, dx_r, ddx_r, q_err, np.zeros(n), f_hat)
        for key in ("J", "dJ", "x", "nle", "J_tip", "M", "C", "g", "tip_position"):
            assert rel(getattr(step.terms, key), getattr(terms, key)) < RTOL, key
        for key in ("J_N", "dJ_N", "Lambda", "J_sharp", "Xi", "J_N_sharp", "theta", "mu_e"):
            assert rel(getattr(step.decomposition, key), getattr(dec, key)) < RTOL, key
        assert step.decomposition.sigma_min == pytest.approx(dec.sigma_min, rel=1e-12)
        for key in ("tau", "tau_task", "tau_null", "e", "s", "F_x", "F_theta"):
            assert rel(getattr(step.torque, key), getattr(torque, key)) < RTOL, key
        leak = terms.J @ terms.Minv @ torque.tau_null
        assert step.leakage == pytest.approx(float(np.linalg.norm(leak)), rel=1e-6, abs=1e-9)
        assert np.array_equal(c.basis.J_N, step.decomposition.J_N)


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
    v, v2, v3, v4, a1, a2, a3, a4 = (rng.standard_normal(5) for _ in range(8))
    dq, vn = np.empty(5), np.empty(5)
    rk4_combine(v, v2, v3, v4, a1, a2, a3, a4, 1e-3, dq, vn)
    assert rel(dq, 1e-3 * (v + 2.0 * v2 + 2.0 * v3 + v4) / 6.0) < 1e-15
    assert rel(vn, v + 1e-3 * (a1 + 2.0 * a2 + 2.0 * a3 + a4) / 6.0) < 1e-15
    rk4_stage(v, v2, a2, 5e-4, dq, vn)
    assert np.array_equal(dq, 5e-4 * v2) and np.array_equal(vn, v + 5e-4 * a2)
    x = rng.standard_normal(7)
    assert all_finite(x, v) and all_finite(np.array([1e308, -1e308]), np.zeros(0))
    for bad in (np.nan, np.inf, -np.inf):
        y = x.copy()
        y[3] = bad
        assert not all_finite(y, v) and not all_finite(v, y)
    assert max_abs(x) == np.abs(x).max()
    assert np.isnan(max_abs(np.array([1.0, np.nan, 2.0])))
