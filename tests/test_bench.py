"""The fast paths of the controller step against the full computations (no timing here).

- the straightforward law of :mod:`vffnull.bench.naive` and ``Controller.step`` give the same
  torque to 1e-9 relative on the planar arm and the Panda: at random states (fresh basis, with
  an external force estimate and the singularity damping active on some), and along
  consecutive control ticks of the bench scenarios (each controller transporting its basis);
- the compiled closed forms (m x m inverses, smallest singular value, polar factor) match
  numpy's full computations;
- the derived matrices of a decomposition (J_N#, d(J_N#)/dt, J_e, J_e^-1, dJ_e, mu_e) equal
  docs/maths.md's formulas;
- the field's deferred distances, its lower bounds and its wrench form of tau_e are exact;
- the running minimum clearance computed from lower bounds equals the plain one.
"""

from __future__ import annotations

import json
import zlib
from collections import Counter
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from vffnull.bench import floor as bench_floor
from vffnull.bench.command import capture_states, floor_calls, load_bench_run, read_pairs, run_bench
from vffnull.bench.floor import plant_floor_calls
from vffnull.bench.naive import NaiveController
from vffnull.control.controller import Controller
from vffnull.control.gains import Gains
from vffnull.control.terms import impedance
from vffnull.dynamics import terms
from vffnull.dynamics.decomposition import compute_decomposition
from vffnull.dynamics.nullspace import NullSpaceBasis
from vffnull.dynamics.terms import TermsComputer
from vffnull.field import FieldParams, ForceField, force_field
from vffnull.kernel.polar import _polar
from vffnull.kernel.spd import _sigma_min, _spd_inv
from vffnull.model.robot import Robot
from vffnull.obstacles.obstacle import Obstacle
from vffnull.obstacles.trajectory import Trajectory
from vffnull.sim import plant
from vffnull.sim.metrics import RunningMetrics
from vffnull.sim.plant import Plant

ROOT = Path(__file__).resolve().parent.parent
TORQUE_RTOL = 1e-9
PARAMS = FieldParams(gamma=0.01, eta0=0.4, eta_min=0.02)
NEAR_FRAME = {"planar": "link3", "panda": "panda_link4"}


def rel(a: np.ndarray, b: np.ndarray) -> float:
    """max|a - b| / max|b|."""
    return float(np.max(np.abs(a - b)) / max(float(np.max(np.abs(b))), 1e-300))


def sphere(radius: float = 0.08) -> Obstacle:
    return Obstacle("ball", "sphere", Trajectory.constant([0.0, 0.0, 0.0]), radius=radius)


def near(robot: Robot, q: np.ndarray, frame: str, rng: np.random.Generator) -> np.ndarray:
    """A sphere centre 0.2-0.3 m from a frame of the arm (in the plane for the planar arm)."""
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    offset = rng.standard_normal(3)
    if robot.task.dim == 2:
        offset[2] = 0.0
    anchor = data.oMf[robot.model.getFrameId(frame)].translation
    return anchor + rng.uniform(0.2, 0.3) * offset / np.linalg.norm(offset)


@pytest.mark.parametrize("name", ["planar", "panda"])
def test_naive_and_fast_torques_agree_at_random_states(name: str, request, draw_states) -> None:
    robot: Robot = request.getfixturevalue(name)
    rng = np.random.default_rng(zlib.crc32(f"bench-{name}".encode()))
    m, n = robot.task.dim, robot.nv
    gains = Gains.from_values(m, n, Ks=8.0, Kp=30.0, K_theta=10.0, Kv=2.0)
    worst, active = 0.0, 0
    for state in draw_states(robot, 8, f"bench-{name}"):
        q_rest = pin.integrate(robot.model, state.q, 0.3 * rng.standard_normal(n))
        fast = Controller(robot, gains, q_rest, ForceField(robot, [sphere()], PARAMS))
        naive = NaiveController(robot, gains, q_rest, [sphere()], PARAMS)
        centre = near(robot, state.q, NEAR_FRAME[name], rng)[None, :]
        x_r, dx_r, ddx_r = (rng.standard_normal(m) for _ in range(3))
        f_hat = rng.standard_normal(m)
        step = fast.step(state.q, state.v, x_r, dx_r, ddx_r, centre, f_hat)
        tau = naive.step(state.q, state.v, x_r, dx_r, ddx_r, centre, f_hat).tau
        assert step.field is not None
        active += int(np.any(step.field.active))
        worst = max(worst, rel(step.tau, tau))
    assert active >= 3  # the field acts at most states
    assert worst < TORQUE_RTOL, worst


def test_naive_and_fast_torques_agree_with_damping(planar: Robot) -> None:
    """Near the stretched arm (sigma_min below the threshold), through the damped path."""
    gains = Gains.from_values(2, 4, Ks=8.0, Kp=30.0, K_theta=10.0, Kv=2.0)
    q_rest = planar.configuration([0.1, 0.2, -0.1, 0.3])
    v = np.array([0.3, -0.2, 0.5, 0.4])
    fast = Controller(planar, gains, q_rest)
    naive = NaiveController(planar, gains, q_rest)
    x_r, dx_r, ddx_r = np.array([3.9, 0.1]), np.array([0.1, 0.0]), np.zeros(2)
    worst = 0.0
    damped = 0
    for a in np.geomspace(0.05, 1e-4, 30):  # consecutive states towards the singularity
        q = planar.configuration([0.0, 0.0, 0.0, a])
        step = fast.step(q, v, x_r, dx_r, ddx_r)
        oracle = naive.step(q, v, x_r, dx_r, ddx_r)
        dec = step.decomposition
        damped += dec.damping2 > 0.0
        assert dec.damping2 == pytest.approx(oracle.damping2, rel=1e-9, abs=1e-15)
        for key in ("J_N", "dJ_N", "Lambda", "J_sharp", "Xi", "J_N_sharp", "mu_e", "theta"):
            worst = max(worst, rel(getattr(dec, key), getattr(oracle, key)))
        worst = max(worst, rel(step.tau, oracle.tau))
    assert damped >= 5
    assert worst < TORQUE_RTOL, worst


@pytest.mark.parametrize("robot_name", ["planar_4dof", "panda"])
def test_naive_and_fast_torques_agree_along_the_bench_states(robot_name: str) -> None:
    states = capture_states(robot_name)[:60]
    run = load_bench_run(robot_name)
    c = run.controller
    naive = NaiveController(c.robot, c.gains, c.q_rest, run.obstacles, run.field.params, c.policy)
    worst = 0.0
    for s in states:
        step = c.step(s.q, s.v, s.x_r, s.dx_r, s.ddx_r, s.positions, None, s.t)
        tau = naive.step(s.q, s.v, s.x_r, s.dx_r, s.ddx_r, s.positions).tau
        worst = max(worst, rel(step.tau, tau))
    assert worst < TORQUE_RTOL, worst


def test_closed_form_inverses_and_singular_values() -> None:
    rng = np.random.default_rng(5)
    for m in (1, 2, 3, 4, 5):
        for _ in range(20):
            J = rng.standard_normal((m, m + 3))
            A = J @ J.T
            inv = np.empty((m, m))
            assert _spd_inv(A, inv)
            assert rel(inv, np.linalg.inv(A)) < 1e-11
            assert np.array_equal(inv, inv.T)
            sigma = np.linalg.svd(J, compute_uv=False)[-1]
            assert _sigma_min(J, A) == pytest.approx(sigma, rel=1e-10)
    # near a singularity: from JJ^T the error is about eps sigma_max^2 / sigma_min, so
    # 1e-10 relative at the damping threshold (1e-2) and about 1e-5 relative at 1e-6
    for m in (2, 3):
        U, _, Vt = np.linalg.svd(rng.standard_normal((m, 7)), full_matrices=False)
        for sigma, tol in ((1e-2, 1e-10), (1e-6, 1e-4)):
            J = U @ np.diag(np.r_[np.ones(m - 1), sigma]) @ Vt
            assert _sigma_min(J, J @ J.T) == pytest.approx(sigma, rel=tol)


def test_polar_factor_closed_forms() -> None:
    rng = np.random.default_rng(6)
    for r in (1, 2, 3, 4, 5):
        for _ in range(10):
            A = rng.standard_normal((8, r))
            w, V = np.linalg.eigh(A.T @ A)
            out = np.empty_like(A)
            assert _polar(A, out)
            assert rel(out, A @ (V / np.sqrt(w)) @ V.T) < 1e-12


@pytest.mark.parametrize("name", ["planar", "panda", "spatial"])
def test_derived_matrices_follow_the_design_note(name: str, request, draw_states) -> None:
    robot: Robot = request.getfixturevalue(name)
    tc = TermsComputer(robot)
    for state in draw_states(robot, 5, f"lazy-{name}"):
        terms = tc.compute(state.q, state.v)
        dec = compute_decomposition(terms, NullSpaceBasis(terms.J))
        M, C, J, dJ = terms.M, terms.C, terms.J, terms.dJ
        J_N, dJ_N = dec.J_N, dec.dJ_N
        Xi_inv = np.linalg.inv(J_N.T @ M @ J_N)
        J_N_sharp = Xi_inv @ J_N.T @ M
        dM = C + C.T
        dXi = dJ_N.T @ M @ J_N + J_N.T @ dM @ J_N + J_N.T @ M @ dJ_N
        dJ_N_sharp = Xi_inv @ (dJ_N.T @ M + J_N.T @ dM - dXi @ J_N_sharp)
        J_e_inv = np.hstack((dec.J_sharp, J_N))
        dJ_e = np.vstack((dJ, dJ_N_sharp))
        mu_e = J_e_inv.T @ (C - M @ J_e_inv @ dJ_e) @ J_e_inv
        assert rel(dec.J_N_sharp, J_N_sharp) < 1e-10
        assert rel(dec.dJ_N_sharp, dJ_N_sharp) < 1e-10
        assert rel(dec.J_e, np.vstack((J, J_N_sharp))) < 1e-10
        assert rel(dec.J_e_inv, J_e_inv) < 1e-12
        assert rel(dec.dJ_e, dJ_e) < 1e-10
        assert rel(dec.mu_e, mu_e) < 1e-10


@pytest.mark.parametrize("name", ["planar", "panda"])
def test_deferred_distances_and_wrench_torque_are_exact(name: str, request, draw_states) -> None:
    robot: Robot = request.getfixturevalue(name)
    rng = np.random.default_rng(zlib.crc32(f"defer-{name}".encode()))
    obstacles = [
        sphere(0.06),
        Obstacle("box", "box", Trajectory.constant([0, 0, 0]), size=(0.1,) * 3),
    ]
    field = ForceField(robot, obstacles, FieldParams(gamma=0.01, eta0=0.25, eta_min=0.01))
    deferred = 0
    for state in draw_states(robot, 10, f"defer-{name}"):
        data = robot.model.createData()
        pin.computeJointJacobians(robot.model, data, state.q)
        centres = np.stack([near(robot, state.q, NEAR_FRAME[name], rng) for _ in obstacles])
        lazy = field.compute(data, centres, q=state.q)
        bound = lazy.clearance_lower_bound()
        deferred += lazy.n_bounded
        eager = field.compute(data, centres)
        one = lazy.link_clearance(0)
        assert one == eager.clearance[0]
        for key in ("eta", "witness_link", "witness_obstacle", "normal", "force", "clearance"):
            assert np.array_equal(getattr(lazy, key), getattr(eager, key)), key
        assert np.all(bound <= eager.clearance)
        # tau_e = sum of point Jacobians^T forces
        expected = np.zeros(robot.nv)
        for i, o in zip(*np.nonzero(eager.active), strict=True):
            J = field.point_jacobian(data, int(i), eager.witness_link[i, o])
            expected += J.T @ eager.force[i, o]
        assert np.allclose(lazy.tau_e, expected, rtol=0, atol=1e-12 * max(1.0, amax(expected)))
    if name == "panda":
        assert deferred > 0  # the meshes' hull bounds defer some pairs


def amax(a: np.ndarray) -> float:
    return float(np.max(np.abs(a)))


def test_bounded_clearance_metric_is_exact(panda: Robot, draw_states) -> None:
    field = ForceField(panda, [sphere(0.06)], FieldParams(gamma=0.01, eta0=0.15, eta_min=0.01))
    rng = np.random.default_rng(9)
    plain = RunningMetrics(0.0, field.n_links)
    folded = np.full(field.n_links, np.inf)
    resolved = 0
    for state in draw_states(panda, 12, "metric-panda"):
        data = panda.model.createData()
        pin.computeJointJacobians(panda.model, data, state.q)
        centre = near(panda, state.q, "panda_link4", rng)[None, :]
        lazy = field.compute(data, centre, q=state.q)
        lazy.fold_clearance(folded)
        resolved += int(lazy.n_resolved > 0)
        clearance = field.compute(data, centre).clearance
        plain.update(0.0, np.zeros(3), np.zeros(7), np.zeros(7), 0.0, clearance, 1.0)
    assert np.array_equal(folded, plain.min_clearance_per_link)
    assert resolved > 0  # some steps needed an exact mesh distance for the minimum


@pytest.mark.parametrize("meshes", ["exact", "convex_hull"])
def test_read_pairs_are_the_nearest_objects_with_a_force(meshes: str, panda: Robot, draw_states):
    """The floor reads what the step read: per pair with a force, its nearest object."""
    params = FieldParams(gamma=0.01, eta0=0.2, eta_min=0.01, meshes=meshes)
    field = ForceField(panda, [sphere(0.06)], params)
    rng = np.random.default_rng(21)
    forces = 0
    for state in draw_states(panda, 8, f"read-{meshes}"):
        data = panda.model.createData()
        pin.computeJointJacobians(panda.model, data, state.q)
        centre = near(panda, state.q, "panda_hand", rng)[None, :]
        lazy = field.compute(data, centre, q=state.q)
        read = read_pairs(field, lazy)
        eta = field._results  # still this step's results
        values = sorted(eta[k].min_distance for k in read)
        active = lazy.active
        assert len(read) == int(np.sum(lazy.eta <= params.eta0)) == int(np.sum(active))
        assert np.allclose(values, np.sort(lazy.eta[active]), rtol=0, atol=0)
        forces += len(read)
    assert forces > 0
    # the floor's calls run at such a state (both variants)
    c = load_bench_run("planar_4dof").controller
    state = capture_states("planar_4dof")[0]
    c.step(state.q, state.v, state.x_r, state.dx_r, state.ddx_r, state.positions, None, state.t)
    assert c.field is not None
    for reads in (True, False):
        floor_calls(c, reads)(state, c.field.last_pairs, ())


class _CountingPin:
    """Stands for the pinocchio module and counts the calls of its functions by name."""

    def __init__(self) -> None:
        self.counts: Counter[str] = Counter()

    def __getattr__(self, name: str) -> object:
        value = getattr(pin, name)
        if not callable(value) or name[:1].isupper():
            return value

        def call(*args: object, **kwargs: object) -> object:
            self.counts[name] += 1
            return value(*args, **kwargs)

        return call


@pytest.mark.parametrize("robot_name", ["planar_4dof", "panda"])
def test_floors_make_the_pinocchio_calls_of_the_step_and_the_plant(
    robot_name: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The bench's floors call the same Pinocchio functions as often as the step and the plant
    (coal's queries are Pinocchio's computeDistance(s))."""
    proxy = _CountingPin()
    for module in (terms, impedance, force_field, plant, bench_floor):
        monkeypatch.setattr(module, "pin", proxy)
    c = load_bench_run(robot_name).controller
    assert c.field is not None
    for state in capture_states(robot_name)[::250]:
        proxy.counts.clear()
        step = c.step(state.q, state.v, state.x_r, state.dx_r, state.ddx_r, state.positions)
        assert step.field is not None
        made = dict(proxy.counts)
        read = read_pairs(c.field, step.field)
        proxy.counts.clear()
        floor_calls(c)(state, c.field.last_pairs, read)
        assert dict(proxy.counts) == made and "computeDistances" in made
        p = Plant(c.robot)
        proxy.counts.clear()
        p.step(state.t, state.q, state.v, step.tau, 1e-3)
        made = dict(proxy.counts)
        proxy.counts.clear()
        plant_floor_calls(p)(state, step.tau)
        assert dict(proxy.counts) == made == {"aba": 4, "integrate": 4}


def test_bench_json_smoke(capsys) -> None:
    """The command runs and prints one JSON object with the figures (tiny call count)."""
    assert run_bench("planar_4dof", as_json=True, calls=20) == 0
    report = json.loads(capsys.readouterr().out)
    figures = report["robots"]["planar_4dof"]
    for key in (
        "step_us_median",
        "step_us_p99",
        "floor_us_median",
        "floor_algorithms_us_median",
        "naive_us_median",
        "sim_real_time_factor",
        "sim_tick_us",
        "sim_floor_us_median",
        "sim_floor_real_time_factor",
        "sim_tick_over_floor",
    ):
        assert figures[key] > 0
    # the tick's library calls alone are cheaper than the whole tick
    assert figures["sim_floor_real_time_factor"] > figures["sim_real_time_factor"]
    assert figures["sim_tick_over_floor"] > 1.0 and len(figures["sim_tick_over_floor_runs"]) == 3
    assert report["machine"]["cores"] >= 1 and "numpy" in report["versions"]
