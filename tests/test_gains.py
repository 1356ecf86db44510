"""Inertia-scaled gains: Kp = R Lambda(q), K_theta = R Xi(q), Kv = W^2 M(q).

- packing: the two rates follow K_theta in ``Gains.packed`` (0: the matrix is used);
- the compiled law with rates gives, to round-off, the torque of the same law with the
  constant gains R Lambda(q) and R Xi(q) of that state; so does the inverse-dynamics law;
- the closed loops with state-dependent gains: Lambda ds/dt + (R Lambda + mu11) s = f - f_hat
  and Xi dtheta/dt + (R Xi + mu22) theta + J_N^T Kv q_err = J_N^T tau_e hold to round-off on
  the random states of test_control (planar arm and Panda), and the leakage stays at round-off;
- Kv = { omega = W }: the impedance torque is -W^2 M q_err, its null-space share is
  -W^2 Xi J_N# q_err (J_N^T M J# = 0) and it does not accelerate the tip;
- scenario files: ``{ rate = R }`` / ``{ omega = W }`` parsed, round-tripped through ``raw`` and
  ``--set``, wrong tables refused with the key path;
- the Kinova and xArm7 scenarios of tests/data run with ``K_theta = { rate = 20 }``: tip error
  after settling < 1e-3 m, positive clearance.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from test_control import (
    LEAK_BOUND,
    LOOP_BOUND,
    amax,
    relative,
    run_step,
    setup,
)

from vffnull.app.runner import build_run, run_scenario
from vffnull.control import Gains, InverseDynamicsLaw, Omega, PaperLaw, Rate
from vffnull.errors import ScenarioError
from vffnull.scenario import load_scenario, scenario_from_dict

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "tests" / "data"
ROBOTS = ("planar", "panda")
RATE_P, RATE_THETA, OMEGA = 40.0, 15.0, 6.0


def rate_gains(robot, *, kv: float | Omega = 2.0) -> Gains:
    return Gains.from_values(
        robot.task.dim, robot.nv, Ks=8.0, Kp=Rate(RATE_P), K_theta=Rate(RATE_THETA), Kv=kv
    )


def constant_equivalent(gains: Gains, dec, M) -> Gains:
    """Constant gains equal to the rate gains at one state."""
    return Gains(Ks=gains.Ks, Kp=gains.Kp_at(dec), K_theta=gains.K_theta_at(dec), Kv=gains.Kv_at(M))


def test_packing_appends_the_rates() -> None:
    g = Gains.from_values(2, 4, Ks=8.0, Kp=Rate(20.0), K_theta=[1.0, 2.0], Kv=Omega(3.0))
    assert g.packed.shape == (4 + 4 + 4 + 2,)
    assert g.packed[-2:].tolist() == [20.0, 0.0]
    assert not g.packed.flags.writeable
    assert g.Kp_rate == 20.0 and g.K_theta_rate == 0.0 and g.Kv_omega == 3.0
    assert np.all(g.Kp == 0.0) and np.all(g.Kv == 0.0) and g.state_dependent
    constant = Gains.from_values(2, 4, Ks=8.0, Kp=30.0, K_theta=10.0, Kv=2.0)
    assert constant.packed[-2:].tolist() == [0.0, 0.0] and not constant.state_dependent
    M = np.diag([1.0, 2.0, 3.0, 4.0])
    np.testing.assert_array_equal(g.Kv_at(M), 9.0 * M)
    np.testing.assert_array_equal(constant.Kv_at(M), constant.Kv)


@pytest.mark.parametrize("bad", [0.0, -1.0, float("nan"), float("inf")])
def test_rates_must_be_positive_and_finite(bad: float) -> None:
    with pytest.raises(ScenarioError, match="rate"):
        Rate(bad)
    with pytest.raises(ScenarioError, match="omega"):
        Omega(bad)


@pytest.mark.parametrize("name", ROBOTS)
@pytest.mark.parametrize("law", [PaperLaw(), InverseDynamicsLaw()], ids=["paper", "inv_dyn"])
def test_rate_law_equals_the_constant_law_at_the_state(name: str, law, request) -> None:
    robot, field, cases = setup(name, request)
    gains = rate_gains(robot)
    for case in cases[:5]:
        step, _ = run_step(robot, field, gains, case)
        dec, terms = step.decomposition, step.terms
        same = constant_equivalent(gains, dec, terms.M)
        task = np.array((case.x_r, case.dx_r, case.ddx_r, case.f_hat))
        tau_in = np.array([-gains.Kv @ pin.difference(robot.model, case.q_rest, case.q)])
        a = law.torque(terms, dec, task, tau_in, gains, ("impedance",))
        b = law.torque(terms, dec, task, tau_in, same, ("impedance",))
        scale = max(amax(b.tau), 1.0)
        assert amax(a.tau - b.tau) < 1e-12 * scale
        assert amax(a.F_theta - b.F_theta) < 1e-12 * max(amax(b.F_theta), 1.0)


@pytest.mark.parametrize("name", ROBOTS)
def test_closed_loops_and_leakage_with_state_dependent_gains(name: str, request) -> None:
    robot, field, cases = setup(name, request)
    gains = rate_gains(robot)
    task_res, null_res, leaks = [], [], []
    for case in cases:
        step, dv = run_step(robot, field, gains, case)
        tm, dec = step.terms, step.decomposition
        assert step.field is not None and dec.damping2 == 0.0
        dx = tm.J @ tm.v
        e = tm.x - case.x_r
        s = dx - (case.dx_r - gains.Ks @ e)
        ddx_s = case.ddx_r - gains.Ks @ (dx - case.dx_r)
        ds = tm.J @ dv + tm.dJ @ tm.v - ddx_s
        # Lambda ds/dt + (R Lambda + mu11) s = f - f_hat
        task_res.append(
            relative([dec.Lambda @ ds, RATE_P * dec.Lambda @ s, dec.mu11 @ s, -case.f, case.f_hat])
        )
        theta = dec.J_N_sharp @ tm.v
        dtheta = dec.J_N_sharp @ dv + dec.dJ_N_sharp @ tm.v
        q_err = pin.difference(robot.model, case.q_rest, tm.q)
        null_res.append(
            relative(
                [
                    dec.Xi @ dtheta,
                    RATE_THETA * dec.Xi @ theta,
                    dec.mu22 @ theta,
                    dec.J_N.T @ (gains.Kv @ q_err),
                    -(dec.J_N.T @ step.field.tau_e),
                ]
            )
        )
        scale = amax(tm.J) * amax(tm.Minv) * max(amax(step.torque.tau_null), 1e-300)
        leaks.append(step.leakage / scale)
        # the decay rates: ds/dt = -R s - Lambda^-1 (mu11 s - f + f_hat)
        predicted = -RATE_P * s - np.linalg.solve(dec.Lambda, dec.mu11 @ s - case.f + case.f_hat)
        assert amax(ds - predicted) < 1e-8 * max(amax(ds), 1.0)
    assert max(task_res) < LOOP_BOUND, task_res
    assert max(null_res) < LOOP_BOUND, null_res
    assert max(leaks) < LEAK_BOUND, leaks


@pytest.mark.parametrize("name", ROBOTS)
def test_omega_stiffness_is_w2_m_and_acts_in_the_null_space_only(name: str, request) -> None:
    robot, field, cases = setup(name, request)
    gains = rate_gains(robot, kv=Omega(OMEGA))
    for case in cases[:5]:
        step, _ = run_step(robot, field, gains, case)
        tm, dec = step.terms, step.decomposition
        q_err = pin.difference(robot.model, case.q_rest, tm.q)
        tau_imp = -(OMEGA**2) * tm.M @ q_err
        share = step.torque.term_torque("impedance")
        np.testing.assert_allclose(
            share, dec.J_N_sharp.T @ (dec.J_N.T @ tau_imp), atol=1e-12 * amax(tau_imp)
        )
        # J_N^T M q_err = Xi J_N# q_err: the task part of q_err is projected out
        np.testing.assert_allclose(
            dec.J_N.T @ tau_imp,
            -(OMEGA**2) * dec.Xi @ (dec.J_N_sharp @ q_err),
            atol=1e-10 * amax(tau_imp),
        )
        reach = amax(tm.J @ tm.Minv @ share) / (amax(tm.J) * amax(tm.Minv) * amax(share))
        assert reach < LEAK_BOUND


# --- scenario files --------------------------------------------------------------------------


def base(**controller) -> dict:
    return {
        "name": "g",
        "duration": 0.1,
        "robot": {
            "urdf": str(ROOT / "robots" / "planar_4dof.urdf"),
            "tip": "ee",
            "task": "xy",
            "q0": [0.785, 0.0, -1.571, 0.0],
        },
        "reference": {"position": [3.2, 1.8]},
        "controller": {"Ks": 8.0, "Kp": 30.0, "K_theta": 10.0, "Kv": 2.0, **controller},
        "field": {"gamma": 0.05, "eta0": 0.8, "eta_min": 0.02},
    }


def test_rate_tables_are_parsed_and_round_trip() -> None:
    s = scenario_from_dict(
        base(Kp={"rate": 40}, K_theta={"rate": 20.0}, Kv={"omega": 5}), base_dir=ROOT
    )
    c = s.controller
    assert c.Kp == Rate(40.0) and c.K_theta == Rate(20.0) and c.Kv == Omega(5.0)
    assert c.K_theta_for(2) == Rate(20.0) and c.Kv_for(4) == Omega(5.0)
    assert s.raw["controller"]["K_theta"] == {"rate": 20.0}
    again = scenario_from_dict(json.loads(json.dumps(s.raw)), base_dir=ROOT)
    assert again.controller == c
    run = build_run(s)
    g = run.controller.gains
    assert (g.Kp_rate, g.K_theta_rate, g.Kv_omega) == (40.0, 20.0, 5.0)


@pytest.mark.parametrize(
    ("key", "value", "match"),
    [
        ("Kp", {"rat": 20}, r"controller\.Kp: expected a number, an array of numbers or \{ rate"),
        (
            "K_theta",
            {"rate": -1},
            r"controller\.K_theta\.rate: expected a number > 0 and <= 1e\+09",
        ),
        ("Kp", {"rate": 2e9}, r"controller\.Kp\.rate: expected a number > 0 and <= 1e\+09 \[1/s\]"),
        ("Kv", {"omega": 2e6}, r"controller\.Kv\.omega: .* <= 1e\+06 \[rad/s\], found 2000000\.0"),
        ("K_theta", {"omega": 20}, r"K_theta = R Xi\(q\)\), found a table"),
        ("Kp", {"omega": 20}, r"Kp = R Lambda\(q\)\), found a table"),
        ("K_theta", {"rate": True}, r"controller\.K_theta\.rate"),
        ("Kv", {"rate": 5}, r"controller\.Kv: .*\{ omega"),
        ("K_theta", {"omega": 5}, r"controller\.K_theta: .*\{ rate"),
        ("Ks", {"rate": 5}, r"controller\.Ks"),
        ("Kp", {"rate": 5, "omega": 2}, r"controller\.Kp"),
    ],
)
def test_wrong_rate_tables_are_refused(key: str, value: dict, match: str) -> None:
    with pytest.raises(ScenarioError, match=match):
        scenario_from_dict(base(**{key: value}), base_dir=ROOT)


def test_rate_from_the_command_line_override() -> None:
    s = load_scenario(ROOT / "scenarios" / "paper_case1.toml", ["controller.K_theta={ rate = 25 }"])
    assert s.controller.K_theta == Rate(25.0)


@pytest.mark.parametrize("name", ["kinova_sphere", "xarm7_sphere"])
def test_new_arms_run_with_rate_gains(name: str) -> None:
    scenario = load_scenario(DATA / f"{name}.toml")
    assert scenario.controller.K_theta == Rate(20.0)
    out = run_scenario(scenario)
    s = out.summary
    assert s["status"] == "ok", s["error"]
    assert s["max_tracking_error_after_settle_m"] < 1e-3
    assert s["min_clearance_m"] > 0.0
    assert s["max_task_leakage"] < 1e-9
    # the field did act: without it the sphere cuts the arm
    off = run_scenario(load_scenario(DATA / f"{name}.toml", ["field.enabled=false"]))
    assert off.summary["min_clearance_m"] < 0.0
