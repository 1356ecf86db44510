"""The inverse-dynamics variant: its closed loops hold to round-off under ABA.

task:  Lambda ds/dt + Kp s = f - f_hat
null:  Xi dtheta/dt + K_theta theta + J_N^T Kv q_err = J_N^T tau_e
and the field's torque does not accelerate the tip.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from conftest import law_torque, load_case, random_states

from vffnull.control.gains import Gains
from vffnull.dynamics.decomposition import compute_decomposition
from vffnull.dynamics.nullspace import NullSpaceBasis
from vffnull.dynamics.terms import TermsComputer

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


def _rel(residual: np.ndarray, *terms: np.ndarray) -> float:
    scale = max(float(np.max(np.abs(t))) for t in terms)
    return float(np.max(np.abs(residual))) / max(scale, 1e-300)


@pytest.mark.parametrize("name", ["planar", "panda", "spatial"])
def test_closed_loops_hold(name: str) -> None:
    robot = load_case(name)
    rng = np.random.default_rng(7)
    m, n = robot.task.dim, robot.nv
    gains = Gains.from_values(m, n, Ks=8.0, Kp=30.0, K_theta=10.0, Kv=2.0)
    computer = TermsComputer(robot)
    data = robot.model.createData()
    worst_task = worst_null = worst_leak = 0.0
    for state in random_states(robot, 10, f"id-{name}"):
        terms = computer.compute(state.q, state.v)
        dec = compute_decomposition(terms, NullSpaceBasis(terms.J))
        x_r, dx_r, ddx_r = (rng.normal(size=m) for _ in range(3))
        q_rest = robot.random_configuration(rng)
        q_err = pin.difference(robot.model, q_rest, state.q)
        tau_e = rng.normal(size=n) * 5.0
        f = rng.normal(size=m) * 3.0
        f_hat = f + rng.normal(size=m)
        out = law_torque(
            "inverse_dynamics", terms, dec, gains, x_r, dx_r, ddx_r, q_err, tau_e, f_hat
        )
        f_world = np.zeros(3)
        f_world[list(robot.task.rows)] = f
        J_tip = pin.computeFrameJacobian(robot.model, data, state.q, robot.tip_id, _LWA)[:3]
        dv = pin.aba(robot.model, data, state.q, state.v, out.tau + J_tip.T @ f_world)
        ddx_s = ddx_r - gains.Ks @ (terms.J @ state.v - dx_r)
        ds = terms.J @ dv + terms.dJ @ state.v - ddx_s
        task = [dec.Lambda @ ds, gains.Kp @ out.s, -(f - f_hat)]
        dtheta = dec.J_N_sharp @ dv + dec.dJ_N_sharp @ state.v
        null = [
            dec.Xi @ dtheta,
            gains.K_theta @ dec.theta,
            dec.J_N.T @ (gains.Kv @ q_err),
            -dec.J_N.T @ tau_e,
        ]
        worst_task = max(worst_task, _rel(sum(task), *task))
        worst_null = max(worst_null, _rel(sum(null), *null))
        leak = terms.J @ (terms.Minv @ out.tau_null)
        worst_leak = max(worst_leak, _rel(leak, terms.J @ (terms.Minv @ out.tau)))
    assert worst_task < 1e-8
    assert worst_null < 1e-8
    assert worst_leak < 1e-10


def test_differs_from_the_paper_law_in_the_null_space() -> None:
    """Same task loop, different null-space impedance: the torques differ where v != 0."""
    robot = load_case("planar")
    state = random_states(robot, 1, "id-vs-paper")[0]
    terms = TermsComputer(robot).compute(state.q, state.v)
    dec = compute_decomposition(terms, NullSpaceBasis(terms.J))
    gains = Gains.from_values(2, 4, Ks=8.0, Kp=30.0, K_theta=10.0, Kv=2.0)
    args = (terms, dec, gains, terms.x, np.zeros(2), np.zeros(2), np.zeros(4), np.zeros(4))
    paper = law_torque("paper", *args)
    inv = law_torque("inverse_dynamics", *args)
    assert np.max(np.abs(paper.tau - inv.tau)) > 1e-3


def test_controller_runs_the_chosen_law() -> None:
    from vffnull.control.controller import Controller
    from vffnull.errors import ScenarioError

    robot = load_case("panda")
    gains = Gains.from_values(3, 7, Ks=8.0, Kp=30.0, K_theta=10.0, Kv=2.0)
    state = random_states(robot, 1, "id-controller")[0]
    q_rest = robot.neutral()
    ref = (np.array([0.3, 0.1, 0.5]), np.zeros(3), np.zeros(3))
    by_law = {}
    for law in ("paper", "inverse_dynamics"):
        controller = Controller(robot, gains, q_rest, law=law)
        by_law[law] = controller.step(state.q, state.v, *ref)
    step = by_law["inverse_dynamics"]
    q_err = pin.difference(robot.model, q_rest, state.q)
    direct = law_torque(
        "inverse_dynamics", step.terms, step.decomposition, gains, *ref, q_err, np.zeros(7)
    )
    assert np.allclose(step.tau, direct.tau, rtol=1e-12, atol=1e-12)
    assert np.max(np.abs(step.tau - by_law["paper"].tau)) > 1e-6
    with pytest.raises(ScenarioError, match=r"controller\.law"):
        Controller(robot, gains, q_rest, law="pd")
