"""Closed-loop simulations: the design note's "Checks a test suite can assert" 7, and the
simulator and plant.

- Check 7, on the paper's case 1 (planar arm, disk moving as y = 2.1 - sin(t - 1)), over the
  first 3 s, which hold the disk's closest approach (t ~ 1.5-2.6 s): with the field on and
  off the tip error trajectories differ by less than 1e-4 m at 1 kHz, while the minimum
  clearance improves (positive with the field, a collision without it); the null-space
  torque's task acceleration (leakage) stays at round-off.
- The spatial chain (a continuous joint, so nq = 7 != nv = 6, and a prismatic joint) runs and
  its configuration stays on the manifold.
- Absurd gains end the run with status "diverged", an error naming the time, and the series
  logged until then.
- The RK4 plant with zero torque and no gravity conserves the kinetic energy, and is fourth
  order.
- A constant external tip force: measured (f_hat = f), the tip stays on the set point;
  unmeasured, it settles at the offset e = (Ks Kp)^-1 f of the target loop
  Lambda ds/dt + (Kp + mu11) s = f, s = de + Ks e.

The largest (or smallest) value of each check is kept in :data:`RESULTS` and printed by
the end-of-run report (tests/conftest.py).
"""

from __future__ import annotations

import dataclasses
import re

import numpy as np
import pinocchio as pin
import pytest

from vffnull.control.controller import Controller
from vffnull.control.gains import Gains
from vffnull.field import FieldParams, ForceField
from vffnull.model.robot import Robot
from vffnull.obstacles.obstacle import Obstacle
from vffnull.obstacles.trajectory import Trajectory
from vffnull.sim.plant import Plant
from vffnull.sim.simulator import SimulationResult, simulate

CASE1_Q0 = (np.pi / 4, 0.0, -np.pi / 2, 0.0)
CASE1_REFERENCE = (3.2, 1.8)
CASE1_DURATION = 3.0  # [s]: the disk's closest approach is at t ~ 1.5-2.6 s
GAINS = {"Ks": 8.0, "Kp": 30.0, "K_theta": 10.0, "Kv": 2.0}

RESULTS: dict[str, float] = {}


def case1_disk() -> Obstacle:
    """The paper's moving disk: a cylinder (axis z) of radius 0.2 m at x = 1.8 m."""
    position = Trajectory.from_spec([1.8, "2.1 - sin(t - 1)", 0.0], "obstacle.position")
    return Obstacle("disk", "cylinder", position, radius=0.2, length=0.5)


def gains_of(robot: Robot, **overrides: float) -> Gains:
    """The case 1 gains for a robot."""
    return Gains.from_values(robot.task.dim, robot.nv, **{**GAINS, **overrides})


def tip_task(robot: Robot, q: np.ndarray) -> np.ndarray:
    """The task components of the tip position at q [m]."""
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    return np.asarray(data.oMf[robot.tip_id].translation[list(robot.task.rows)]).copy()


_CASE1: dict[bool, SimulationResult] = {}


def case1(planar: Robot, field_on: bool) -> SimulationResult:
    """The first CASE1_DURATION seconds of case 1, with the field on or off (run once)."""
    if field_on not in _CASE1:
        q0 = planar.configuration(CASE1_Q0)
        disk = case1_disk()
        params = FieldParams(gamma=0.05, eta0=0.8, eta_min=0.02, enabled=field_on)
        controller = Controller(planar, gains_of(planar), q0, ForceField(planar, [disk], params))
        reference = Trajectory.constant(CASE1_REFERENCE)
        _CASE1[field_on] = simulate(
            controller, q0, reference, [disk], CASE1_DURATION, log_every=1, settle_time=2.0
        )
    return _CASE1[field_on]


# --- check 7 ---------------------------------------------------------------------------------


def test_check7_field_changes_the_clearance_not_the_tip(planar: Robot) -> None:
    on, off = case1(planar, True), case1(planar, False)
    assert on.status == "ok" and off.status == "ok", (on.error, off.error)
    assert on.ticks == off.ticks == round(CASE1_DURATION / 1e-3) + 1
    # the tip error trajectories, sampled at every 1 kHz tick
    np.testing.assert_array_equal(on.series["t"], off.series["t"])
    e_on = on.series["x"] - on.series["x_ref"]
    e_off = off.series["x"] - off.series["x_ref"]
    difference = float(np.max(np.linalg.norm(e_on - e_off, axis=1)))
    RESULTS["check 7: max |e_on - e_off| [m]"] = difference
    assert difference < 1e-4
    # ... although the field does act, and a lot
    assert on.metrics.max_abs_field_torque > 1.0
    assert off.metrics.max_abs_field_torque == 0.0
    # the tip converges in both runs (the error is the same)
    assert np.linalg.norm(e_on[0]) > 0.1
    assert np.linalg.norm(e_on[-1]) < 1e-3 * np.linalg.norm(e_on[0])
    # clearance: positive with the field, a collision without it
    c_on = float(np.min(on.metrics.min_clearance_per_link))
    c_off = float(np.min(off.metrics.min_clearance_per_link))
    RESULTS["check 7: min clearance, field on [m]"] = c_on
    RESULTS["check 7: min clearance, field off [m]"] = c_off
    assert c_on > 0.05
    assert c_off < 0.0
    assert c_on > c_off + 0.2
    np.testing.assert_allclose(
        on.series["clearance"].min(axis=0), on.metrics.min_clearance_per_link, rtol=0, atol=0
    )


def test_check7_leakage_at_round_off(planar: Robot) -> None:
    on = case1(planar, True)
    RESULTS["check 7: max leakage [m/s^2]"] = on.metrics.max_leakage
    assert on.metrics.max_leakage < 1e-9
    assert np.max(on.series["leakage"]) <= on.metrics.max_leakage
    # the null-space torque is far from zero: the bound is not vacuous
    assert np.max(np.abs(on.series["tau_null"])) > 1.0


# --- the spatial chain -----------------------------------------------------------------------


def test_spatial_chain_stays_on_the_manifold(spatial: Robot, draw_states) -> None:
    assert spatial.nq == 7 and spatial.nv == 6
    kinds = [j.kind for j in spatial.joints]
    assert "prismatic" in kinds and kinds.count("continuous") == 1
    continuous = spatial.joints[kinds.index("continuous")]
    q0 = draw_states(spatial, 1, "simulation-spatial")[0].q
    x0 = tip_task(spatial, q0)
    reference = Trajectory.constant(x0 + np.array([0.03, -0.02, 0.02]))
    gains = gains_of(spatial, Ks=5.0, Kp=10.0, K_theta=2.0, Kv=0.5)
    result = simulate(Controller(spatial, gains, q0), q0, reference, [], 0.6, log_every=5)
    assert result.status == "ok", result.error
    q = result.series["q"]
    assert q.shape[1] == 7 and result.series["v"].shape[1] == 6
    pair = q[:, continuous.idx_q : continuous.idx_q + 2]
    drift = float(np.max(np.abs(np.linalg.norm(pair, axis=1) - 1.0)))
    RESULTS["spatial: max | |(cos, sin)| - 1 |"] = drift
    assert drift < 1e-12
    # the continuous joint does move, and the tip converges
    angle = np.arctan2(pair[:, 1], pair[:, 0])
    assert np.ptp(angle) > 1e-3
    err = np.linalg.norm(result.series["x"] - result.series["x_ref"], axis=1)
    assert err[-1] < 0.2 * err[0]
    assert result.metrics.max_leakage < 1e-9


# --- divergence ------------------------------------------------------------------------------


@pytest.mark.filterwarnings("ignore::RuntimeWarning")
def test_absurd_gains_diverge_with_a_partial_series(planar: Robot) -> None:
    q0 = planar.configuration(CASE1_Q0)
    gains = gains_of(planar, Kp=1e12, Ks=1e9)
    reference = Trajectory.constant(CASE1_REFERENCE)
    result = simulate(Controller(planar, gains, q0), q0, reference, [], 1.0, log_every=1)
    assert result.status == "diverged"
    assert result.error is not None
    match = re.search(r"t = (\d+\.\d+) s", result.error)
    assert match, result.error
    t_error = float(match.group(1))
    assert 0.0 < t_error < 1.0
    assert result.sim_time < 1.0
    n = len(result.series["t"])
    assert 0 < n < round(1.0 / 1e-3)
    assert result.series["q"].shape == (n, planar.nq)
    assert result.series["t"][-1] <= t_error
    assert np.all(np.isfinite(result.series["t"]))


def test_a_plant_state_that_is_not_finite_stops_the_run_naming_it(
    planar: Robot, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The plant's output is checked by the next controller step: the run stops there, the
    message names the plant state and the time, and the log up to then is kept."""
    step = Plant.step

    def broken(self: Plant, t: float, q: np.ndarray, v: np.ndarray, tau, h: float, **kw):
        q, v = step(self, t, q, v, tau, h, **kw)
        if t >= 0.0495:
            v = v.copy()
            v[2] = np.nan
        return q, v

    monkeypatch.setattr(Plant, "step", broken)
    q0 = planar.configuration(CASE1_Q0)
    reference = Trajectory.constant(CASE1_REFERENCE)
    result = simulate(Controller(planar, gains_of(planar), q0), q0, reference, [], 0.2, log_every=1)
    assert result.status == "diverged"
    assert result.error is not None
    assert result.error.startswith("t = 0.0510 s: the plant state v is not finite"), result.error
    assert result.series["t"][-1] == pytest.approx(0.050)
    assert np.all(np.isfinite(result.series["v"]))


# --- the plant -------------------------------------------------------------------------------


def without_gravity(robot: Robot) -> Robot:
    """A copy of the robot whose model has zero gravity (the fixtures stay untouched)."""
    model = pin.Model(robot.model)
    model.gravity = pin.Motion.Zero()
    return dataclasses.replace(robot, model=model)


def kinetic_energy(model: pin.Model, q: np.ndarray, v: np.ndarray) -> float:
    """1/2 v^T M(q) v [J]."""
    M = pin.crba(model, model.createData(), q)
    M = np.triu(M) + np.triu(M, 1).T
    return 0.5 * float(v @ M @ v)


def free_motion(
    robot: Robot, q: np.ndarray, v: np.ndarray, h: float, duration: float
) -> list[tuple[np.ndarray, np.ndarray]]:
    """Integrate the plant with zero torque for ``duration`` [s] at step h [s]."""
    plant = Plant(robot)
    tau = np.zeros(robot.nv)
    states = [(q, v)]
    for k in range(round(duration / h)):
        q, v = plant.step(k * h, q, v, tau, h)
        states.append((q, v))
    return states


@pytest.mark.parametrize("name", ["planar", "spatial"])
def test_rk4_conserves_kinetic_energy_without_torque_and_gravity(
    name: str, request, draw_states
) -> None:
    robot = without_gravity(request.getfixturevalue(name))
    state = draw_states(robot, 1, f"energy-{name}")[0]
    states = free_motion(robot, state.q, state.v, 1e-3, 1.0)
    energies = np.array([kinetic_energy(robot.model, q, v) for q, v in states])
    drift = float(np.max(np.abs(energies - energies[0])) / energies[0])
    RESULTS[f"plant: kinetic energy drift over 1 s ({name})"] = drift
    assert drift < 1e-8
    # the motion is not trivial
    assert np.linalg.norm(pin.difference(robot.model, states[0][0], states[-1][0])) > 0.1
    if name == "spatial":
        j = next(j for j in robot.joints if j.kind == "continuous")
        pair = np.array([q[j.idx_q : j.idx_q + 2] for q, _ in states])
        assert np.max(np.abs(np.linalg.norm(pair, axis=1) - 1.0)) < 1e-12


def test_rk4_is_fourth_order(planar: Robot, draw_states) -> None:
    state = draw_states(planar, 1, "order-planar")[0]

    def final(h: float) -> np.ndarray:
        q, v = free_motion(planar, state.q, state.v, h, 0.2)[-1]
        return np.concatenate((q, v))

    reference = final(2.5e-4)
    e1 = np.max(np.abs(final(4e-3) - reference))
    e2 = np.max(np.abs(final(2e-3) - reference))
    ratio = float(e1 / e2)
    RESULTS["plant: RK4 error ratio at h and h/2"] = ratio
    assert 12.0 < ratio < 20.0


@pytest.mark.parametrize("name", ["planar", "spatial"])
def test_plant_fast_path_equals_the_force_path(name: str, request, draw_states) -> None:
    """Without a force the plant skips the force's calls: the same numbers, bit for bit."""
    robot = request.getfixturevalue(name)
    plain = Plant(robot)
    zero = Plant(robot, lambda t: np.zeros(3))
    rng = np.random.default_rng(3)
    for state in draw_states(robot, 5, f"fast-plant-{name}"):
        tau = rng.normal(size=robot.nv)
        q1, v1 = plain.step(0.1, state.q, state.v, tau, 1e-3)
        q2, v2 = zero.step(0.1, state.q, state.v, tau, 1e-3)
        assert np.array_equal(q1, q2) and np.array_equal(v1, v2)
        assert not np.array_equal(v1, state.v)


@pytest.mark.parametrize("name", ["planar", "spatial"])
def test_plant_step_is_the_docstrings_rk4_bit_for_bit(name: str, request, draw_states) -> None:
    """The compiled stages and sums do numpy's operations in numpy's order."""
    robot = request.getfixturevalue(name)
    model = robot.model
    data = model.createData()
    plant = Plant(robot)
    rng = np.random.default_rng(8)
    for state in draw_states(robot, 10, f"rk4-numpy-{name}"):
        q, v, tau, h = state.q, state.v, rng.normal(size=robot.nv), 1e-3

        def aba(q_i: np.ndarray, v_i: np.ndarray, tau: np.ndarray = tau) -> np.ndarray:
            return np.array(pin.aba(model, data, q_i, v_i, tau))

        a1 = aba(q, v)
        v2 = v + 0.5 * h * a1
        a2 = aba(pin.integrate(model, q, 0.5 * h * v), v2)
        v3 = v + 0.5 * h * a2
        a3 = aba(pin.integrate(model, q, 0.5 * h * v2), v3)
        v4 = v + h * a3
        a4 = aba(pin.integrate(model, q, h * v3), v4)
        q_ref = pin.integrate(model, q, h * (v + 2.0 * v2 + 2.0 * v3 + v4) / 6.0)
        v_ref = v + h * (a1 + 2.0 * a2 + 2.0 * a3 + a4) / 6.0
        q1, v1 = plant.step(0.0, q, v, tau, h)
        assert np.array_equal(q1, q_ref) and np.array_equal(v1, v_ref)
        # new arrays: a second step does not change the first one's results
        q1c, v1c = q1.copy(), v1.copy()
        plant.step(0.0, q1, v1, tau, h)
        assert np.array_equal(q1, q1c) and np.array_equal(v1, v1c)


# --- external force --------------------------------------------------------------------------


def test_measured_force_is_rejected_unmeasured_gives_the_predicted_offset(planar: Robot) -> None:
    """The tip starts on the set point at rest; a rest configuration away from q0 keeps the
    joints moving in the null space meanwhile (so the coupling terms are not zero)."""
    q0 = planar.configuration(CASE1_Q0)
    q_rest = planar.configuration([np.pi / 4 + 0.3, -0.2, -np.pi / 2, 0.3])
    x0 = tip_task(planar, q0)
    f = np.array([3.0, -2.0, 0.0])  # constant tip force [N], world frame
    force = Trajectory.constant(f)
    reference = Trajectory.constant(x0)
    gains = gains_of(planar)
    errors = {}
    for measured in (True, False):
        result = simulate(
            Controller(planar, gains, q_rest),
            q0,
            reference,
            [],
            2.0,
            log_every=10,
            force=force,
            force_measured=measured,
        )
        assert result.status == "ok", result.error
        errors[measured] = result.series["x"] - result.series["x_ref"]
        joint_motion = np.ptp(result.series["joint_angles"], axis=0)
        assert np.max(joint_motion) > 0.05, joint_motion
    measured_max = float(np.max(np.abs(errors[True])))
    offset = errors[False][-1]
    predicted = f[:2] / (GAINS["Ks"] * GAINS["Kp"])
    RESULTS["force: max |e| measured [m]"] = measured_max
    RESULTS["force: final e unmeasured / predicted - 1"] = float(
        np.max(np.abs(offset / predicted - 1.0))
    )
    assert measured_max < 1e-6
    np.testing.assert_allclose(offset, predicted, rtol=1e-2)
    assert measured_max < 1e-3 * np.linalg.norm(offset)


def test_the_divergence_watch_keeps_its_ticks_in_time_order(planar: Robot) -> None:
    """The watch keeps every STRIDE-th tick and the last two, oldest first, each once: also
    when the last tick is one of the sampled ones."""
    from vffnull.sim.divergence import STRIDE, WINDOW, DivergenceWatch

    q0 = planar.configuration(CASE1_Q0)
    controller = Controller(planar, gains_of(planar), q0)
    ref = Trajectory.constant(CASE1_REFERENCE).evaluate(0.0)
    step = controller.step(q0, np.zeros(planar.nv), *ref)
    for ticks in (1, 2, STRIDE, STRIDE + 1, 3 * WINDOW + 1):
        watch = DivergenceWatch(controller, 1e-3)
        for k in range(ticks):
            watch.record(k * 1e-3, q0, step)
        times = [tick.t for tick in watch._ticks()]
        assert times == sorted(set(times)), (ticks, times)
        assert times[-1] == pytest.approx((ticks - 1) * 1e-3)
        if ticks >= 2:
            assert times[-2] == pytest.approx((ticks - 2) * 1e-3)
        assert len(times) <= WINDOW // STRIDE + 2


def test_a_divergence_after_one_tick_says_what_its_torque_was_made_of(planar: Robot) -> None:
    """With one finite tick kept there is no growth to show: the watch says how large the
    torque was, where, and which part made most of it (here the field's, 1e9 N on a link in
    contact, through the null space)."""
    from vffnull.sim.divergence import DivergenceWatch

    q0 = planar.configuration(CASE1_Q0)
    params = FieldParams(gamma=0.05, eta0=0.8, eta_min=0.02, f_max=1e9)
    disk = Obstacle(
        "disk", "cylinder", Trajectory.constant((0.3, 0.3, 0.0)), radius=0.3, length=1.0
    )
    field = ForceField(planar, [disk], params)
    controller = Controller(planar, gains_of(planar), q0, field)
    ref = Trajectory.constant(CASE1_REFERENCE).evaluate(0.0)
    step = controller.step(q0, np.zeros(planar.nv), *ref, np.array([[0.3, 0.3, 0.0]]))
    watch = DivergenceWatch(controller, 1e-3)
    assert watch.explain() == ""  # (no tick)
    watch.record(0.0, q0, step)
    text = watch.explain()
    j = int(np.argmax(np.abs(step.tau)))
    assert text.startswith(
        f"after one tick (t = 0.0000 s), whose law's torque reached {abs(step.tau[j]):.3g} N m "
        f"at joint {planar.joint_names[j]!r}; the largest part there: "
    ), text
    assert text.endswith("from the null-space term 'field'"), text
