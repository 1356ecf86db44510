"""The closed loop, checked against the design note's "Checks a test suite can assert" 5.

On 10 seeded random states of the planar arm and of the Panda, each with a random reference
(x_r, dx_r, ddx_r), a random external tip force f and a random estimate f_hat of it, a rest
configuration q_rest != q and a sphere close enough to some links that tau_e != 0:

- dv comes from ABA under the controller's torque plus the tip force,
  dv = aba(q, v, tau + J_tip^T f_world) with the task components of f_world equal to f;
- the task target loop  Lambda ds/dt + (Kp + mu11) s = f - f_hat,
  ds/dt = J dv + dJ v - ddx_s, holds to round-off;
- the null-space target loop  Xi dtheta/dt + (K_theta + mu22) theta + J_N^T Kv q_err
  = J_N^T tau_e,  dtheta/dt = J_N# dv + d(J_N#)/dt v, holds to round-off;
- the field's torque J_N#^T J_N^T tau_e does not accelerate the tip: J M^-1 (it) = 0, and the
  step's own leakage |J M^-1 tau_null| is at round-off;
- the paper's printed eq. (20), dx_s = dx_r + Ks e, fails the task loop (its residual is of the
  order of the terms) and, simulated, drives the tip error away instead of to zero.

The controller's step advances its transported basis, so the residuals use the decomposition
the step itself used (``step.decomposition``). The largest residual of each check is kept in
:data:`RESIDUALS` and reported at the end of the test run (tests/conftest.py).
"""

from __future__ import annotations

import zlib
from typing import NamedTuple

import numpy as np
import pinocchio as pin
import pytest
from conftest import State

from vffnull.control.controller import Controller, ControllerStep
from vffnull.control.gains import Gains
from vffnull.field import FieldParams, FieldResult, ForceField
from vffnull.model.robot import Robot
from vffnull.obstacles.obstacle import Obstacle
from vffnull.obstacles.trajectory import Trajectory
from vffnull.sim.simulator import simulate

N_STATES = 10
LOOP_BOUND = 1e-8
LEAK_BOUND = 1e-12
ROBOTS = ("planar", "panda")
GAINS = {"Ks": 8.0, "Kp": 30.0, "K_theta": 10.0, "Kv": 2.0}
FIELD = FieldParams(gamma=0.05, eta0=0.5, eta_min=0.02)
SPHERE_RADIUS = 0.1
# link whose neighbourhood the sphere is placed in: the planar arm's third link, the Panda's
# elbow (the frame of panda_link4 sits at the elbow joint)
NEAR_FRAME = {"planar": "link3", "panda": "panda_link4"}

# check -> robot -> largest residual seen
RESIDUALS: dict[str, dict[str, float]] = {}


def record(check: str, robot: str, value: float) -> None:
    """Keep the largest value of ``check`` on ``robot``."""
    row = RESIDUALS.setdefault(check, {})
    row[robot] = max(row.get(robot, 0.0), value)


def amax(a: np.ndarray) -> float:
    """Largest absolute entry."""
    return float(np.max(np.abs(a)))


def relative(parts: list[np.ndarray]) -> float:
    """max|sum of parts| / the largest max|part| (the round-off scale of the sum)."""
    return amax(np.sum(parts, axis=0)) / max(max(amax(p) for p in parts), 1e-300)


class Case(NamedTuple):
    """One closed-loop test case."""

    q: np.ndarray
    v: np.ndarray
    x_r: np.ndarray
    dx_r: np.ndarray
    ddx_r: np.ndarray
    f: np.ndarray
    f_hat: np.ndarray
    q_rest: np.ndarray
    obstacle: np.ndarray


def make_field(robot: Robot) -> ForceField:
    """The force field with one sphere (placed per state through ``obstacle_positions``)."""
    sphere = Obstacle("ball", "sphere", Trajectory.constant([0.0, 0.0, 0.0]), radius=SPHERE_RADIUS)
    return ForceField(robot, [sphere], FIELD)


def field_at(robot: Robot, field: ForceField, q: np.ndarray, centre: np.ndarray) -> FieldResult:
    """The field at q for a sphere at ``centre``."""
    data = robot.model.createData()
    pin.computeJointJacobians(robot.model, data, q)
    pin.framesForwardKinematics(robot.model, data, q)
    return field.compute(data, centre[None, :])


def place_sphere(
    robot: Robot, field: ForceField, q: np.ndarray, frame: str, rng: np.random.Generator
) -> np.ndarray | None:
    """A sphere centre near ``frame`` with no contact and at least one active pair."""
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    anchor = data.oMf[robot.model.getFrameId(frame)].translation
    for _ in range(50):
        offset = rng.standard_normal(3)
        if robot.task.dim == 2:  # planar arm: stay in its plane
            offset[2] = 0.0
        centre = anchor + (SPHERE_RADIUS + 0.25) * offset / np.linalg.norm(offset)
        res = field_at(robot, field, q, centre)
        if np.min(res.eta) > 2 * FIELD.eta_min and np.any(res.active):
            return centre
    return None


def make_cases(robot: Robot, name: str, states: list[State], field: ForceField) -> list[Case]:
    """Random references, forces, rest configurations and sphere positions for the states."""
    rng = np.random.default_rng(zlib.crc32(f"control-{name}".encode()))
    m, n = robot.task.dim, robot.nv
    cases = []
    for s in states:
        centre = place_sphere(robot, field, s.q, NEAR_FRAME[name], rng)
        if centre is None:
            continue
        data = robot.model.createData()
        pin.framesForwardKinematics(robot.model, data, s.q)
        x = data.oMf[robot.tip_id].translation[list(robot.task.rows)]
        cases.append(
            Case(
                q=s.q,
                v=s.v,
                x_r=x + 0.1 * rng.standard_normal(m),
                dx_r=0.3 * rng.standard_normal(m),
                ddx_r=rng.standard_normal(m),
                f=5.0 * rng.standard_normal(m),
                f_hat=5.0 * rng.standard_normal(m),
                q_rest=pin.integrate(robot.model, s.q, 0.5 * rng.standard_normal(n)),
                obstacle=centre,
            )
        )
    return cases


_CACHE: dict[str, tuple[Robot, ForceField, list[Case]]] = {}


def setup(name: str, request: pytest.FixtureRequest) -> tuple[Robot, ForceField, list[Case]]:
    """Robot, field and the N_STATES cases of a robot (built once per session)."""
    if name not in _CACHE:
        robot = request.getfixturevalue(name)
        draw = request.getfixturevalue("draw_states")
        field = make_field(robot)
        cases = make_cases(robot, name, draw(robot, N_STATES + 5, f"control-{name}"), field)
        _CACHE[name] = (robot, field, cases[:N_STATES])
    return _CACHE[name]


def run_step(
    robot: Robot, field: ForceField, gains: Gains, case: Case
) -> tuple[ControllerStep, np.ndarray]:
    """One controller step at the case's state (fresh basis) and dv from ABA with the force."""
    controller = Controller(robot, gains, case.q_rest, field)
    step = controller.step(
        case.q, case.v, case.x_r, case.dx_r, case.ddx_r, case.obstacle[None, :], case.f_hat
    )
    f_world = np.zeros(3)
    f_world[list(robot.task.rows)] = case.f
    tau_plant = step.tau + step.terms.J_tip.T @ f_world
    dv = pin.aba(robot.model, robot.model.createData(), case.q, case.v, tau_plant)
    return step, np.asarray(dv)


def task_residual(step: ControllerStep, dv: np.ndarray, gains: Gains, case: Case) -> float:
    """Lambda ds/dt + (Kp + mu11) s - (f - f_hat), relative to its largest term.

    s and ddx_s are recomputed here with the design note's dx_s = dx_r - Ks e.
    """
    tm, dec = step.terms, step.decomposition
    dx = tm.J @ tm.v
    e = tm.x - case.x_r
    s = dx - (case.dx_r - gains.Ks @ e)
    ddx_s = case.ddx_r - gains.Ks @ (dx - case.dx_r)
    ddx = tm.J @ dv + tm.dJ @ tm.v
    return relative(
        [
            dec.Lambda @ ddx,
            -dec.Lambda @ ddx_s,
            gains.Kp @ s,
            dec.mu11 @ s,
            -case.f,
            case.f_hat,
        ]
    )


def null_residual(
    model: pin.Model,
    step: ControllerStep,
    dv: np.ndarray,
    gains: Gains,
    case: Case,
    tau_e_sign: float = 1.0,
) -> float:
    """Xi dtheta/dt + (K_theta + mu22) theta + J_N^T Kv q_err - J_N^T tau_e, relative.

    ``tau_e_sign=-1`` evaluates the loop with the paper's printed sign of eq. (29) instead.
    """
    tm, dec = step.terms, step.decomposition
    assert step.field is not None
    theta = dec.J_N_sharp @ tm.v
    dtheta = dec.J_N_sharp @ dv + dec.dJ_N_sharp @ tm.v
    q_err = pin.difference(model, case.q_rest, tm.q)
    return relative(
        [
            dec.Xi @ dtheta,
            gains.K_theta @ theta,
            dec.mu22 @ theta,
            dec.J_N.T @ (gains.Kv @ q_err),
            -tau_e_sign * (dec.J_N.T @ step.field.tau_e),
        ]
    )


def gains_of(robot: Robot, **overrides: float) -> Gains:
    """The test gains for a robot."""
    return Gains.from_values(robot.task.dim, robot.nv, **{**GAINS, **overrides})


def printed_eq20_gains(gains: Gains) -> Gains:
    """Gains that turn the law into the paper's printed eq. (20).

    With Ks -> -Ks the law's dx_s = dx_r - Ks e becomes dx_r + Ks e and its
    ddx_s = ddx_r - Ks (dx - dx_r) becomes ddx_r + Ks (dx - dx_r): exactly the printed law.
    """
    return Gains(Ks=-gains.Ks, Kp=gains.Kp, K_theta=gains.K_theta, Kv=gains.Kv)


# --- tests -----------------------------------------------------------------------------------


@pytest.mark.parametrize("name", ROBOTS)
def test_cases_have_a_field_torque_and_a_rest_offset(name: str, request) -> None:
    robot, field, cases = setup(name, request)
    assert len(cases) == N_STATES
    for case in cases:
        res = field_at(robot, field, case.q, case.obstacle)
        assert np.min(res.eta) > 0.0
        assert amax(res.tau_e) > 1e-3
        assert amax(pin.difference(robot.model, case.q_rest, case.q)) > 0.05


@pytest.mark.parametrize("name", ROBOTS)
def test_check5_closed_loop_task_and_null_space(name: str, request) -> None:
    robot, field, cases = setup(name, request)
    gains = gains_of(robot)
    task, null = [], []
    for case in cases:
        step, dv = run_step(robot, field, gains, case)
        assert step.decomposition.damping2 == 0.0
        assert step.field is not None and np.any(step.field.active)
        task.append(task_residual(step, dv, gains, case))
        null.append(null_residual(robot.model, step, dv, gains, case))
    for value in task:
        record("task loop", name, value)
    for value in null:
        record("null-space loop", name, value)
    assert max(task) < LOOP_BOUND, task
    assert max(null) < LOOP_BOUND, null


@pytest.mark.parametrize("name", ROBOTS)
def test_check5_closed_loop_with_a_transported_basis(name: str, request) -> None:
    """The same loops along 20 ticks of one controller, whose basis is transported (not the
    fresh SVD basis of a first step)."""
    robot, field, cases = setup(name, request)
    gains = gains_of(robot)
    f_world = np.zeros(3)
    worst = 0.0
    for case in cases[:3]:
        controller = Controller(robot, gains, case.q_rest, field)
        f_world[list(robot.task.rows)] = case.f
        for k in range(20):
            q = pin.integrate(robot.model, case.q, 1e-3 * k * case.v)
            step = controller.step(
                q, case.v, case.x_r, case.dx_r, case.ddx_r, case.obstacle[None, :], case.f_hat
            )
            dv = pin.aba(
                robot.model,
                robot.model.createData(),
                q,
                case.v,
                step.tau + step.terms.J_tip.T @ f_world,
            )
            at_q = case._replace(q=q)
            worst = max(
                worst,
                task_residual(step, dv, gains, at_q),
                null_residual(robot.model, step, dv, gains, at_q),
            )
        # the basis did move away from the SVD basis of the last state
        fresh = Controller(robot, gains, case.q_rest, field).step(
            q, case.v, case.x_r, case.dx_r, case.ddx_r, case.obstacle[None, :], case.f_hat
        )
        assert amax(fresh.decomposition.J_N - step.decomposition.J_N) > 1e-6
    record("task and null loops, transported basis", name, worst)
    assert worst < LOOP_BOUND


@pytest.mark.parametrize("name", ROBOTS)
def test_check5_field_torque_does_not_accelerate_the_tip(name: str, request) -> None:
    robot, field, cases = setup(name, request)
    gains = gains_of(robot)
    for case in cases:
        step, _ = run_step(robot, field, gains, case)
        tm, dec = step.terms, step.decomposition
        assert step.field is not None
        tau_e = step.field.tau_e
        tau_field = dec.J_N_sharp.T @ (dec.J_N.T @ tau_e)
        np.testing.assert_allclose(
            step.torque.tau_field, tau_field, rtol=0, atol=1e-12 * amax(tau_e)
        )
        scale = amax(tm.J) * amax(tm.Minv)
        # the field's share of the torque is not zero, it only does not reach the tip
        assert amax(tau_field) > 1e-3 * amax(tau_e)
        leak_field = amax(tm.J @ tm.Minv @ tau_field) / (scale * amax(tau_field))
        leak_step = step.leakage / (scale * max(amax(step.torque.tau_null), 1e-300))
        # the full torque does reach the tip: the bound is not vacuous
        reach = amax(tm.J @ tm.Minv @ tau_e) / (scale * amax(tau_e))
        record("J M^-1 J_N#^T J_N^T tau_e", name, leak_field)
        record("step.leakage (relative)", name, leak_step)
        assert leak_field < LEAK_BOUND
        assert leak_step < LEAK_BOUND
        assert reach > 1e-4


@pytest.mark.parametrize("name", ROBOTS)
def test_printed_eq20_fails_the_task_loop(name: str, request) -> None:
    robot, field, cases = setup(name, request)
    gains = gains_of(robot)
    wrong = printed_eq20_gains(gains)
    smallest = np.inf
    for case in cases:
        step, dv = run_step(robot, field, wrong, case)
        smallest = min(smallest, task_residual(step, dv, gains, case))
    RESIDUALS.setdefault("printed eq. 20, task loop (smallest)", {})[name] = smallest
    assert smallest > 1e-2


def test_printed_eq20_diverges_in_simulation(planar: Robot) -> None:
    """From 1 cm off the set point, the corrected law closes the gap, the printed one widens it."""
    q0 = planar.configuration([np.pi / 4, 0.0, -np.pi / 2, 0.0])
    data = planar.model.createData()
    pin.framesForwardKinematics(planar.model, data, q0)
    x0 = data.oMf[planar.tip_id].translation[:2]
    reference = Trajectory.constant(x0 + np.array([0.01, 0.0]))
    gains = gains_of(planar)
    errors = {}
    for label, g in (("corrected", gains), ("printed", printed_eq20_gains(gains))):
        result = simulate(Controller(planar, g, q0), q0, reference, [], 0.5, log_every=50)
        err = np.linalg.norm(result.series["x"] - result.series["x_ref"], axis=1)
        errors[label] = err
    assert errors["corrected"][-1] < 0.1 * errors["corrected"][0]
    assert errors["printed"][-1] > 10 * errors["printed"][0]


@pytest.mark.parametrize("name", ROBOTS)
def test_check5_residuals_are_sensitive(name: str, request) -> None:
    """The loop residuals do see a missing f_hat and a wrong sign of the field torque."""
    robot, field, cases = setup(name, request)
    gains = gains_of(robot)
    case = cases[0]
    step, dv = run_step(robot, field, gains, case._replace(f_hat=np.zeros(robot.task.dim)))
    assert task_residual(step, dv, gains, case) > 1e-3
    step, dv = run_step(robot, field, gains, case)
    assert null_residual(robot.model, step, dv, gains, case, tau_e_sign=-1.0) > 1e-3
