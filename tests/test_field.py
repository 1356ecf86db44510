"""The virtual force field, checked against docs/maths.md's "What the tests check" 6.

- The force law: zero at and beyond eta0, continuous at eta_min with the default f_max,
  saturated at an explicit f_max, the printed eq. (28) with ``exact_gradient=False``, and
  |f| = -dU/deta by central differences; stated once (the compiled
  :func:`vffnull.kernel.force_magnitude`, which FieldParams, the law module and the step's
  pair selection all evaluate).
- The joint torque: tau_e = -dU/dq by central differences along random directions
  (U(q) = sum of the potentials of all link-obstacle pairs) on the planar arm and the Panda
  with a sphere (coal's distance to a sphere is exact; its cylinder-cylinder GJK normal is only
  about 1e-5 accurate at edges, so a sphere keeps the check at round-off).
- A small joint step along tau_e increases every active distance, with one active pair and
  with several.
- Contact: a link in penetration gets the saturated force, pushing it out, with one logged
  warning and no crash.
- Geometry: the force points from the obstacle to the link, the clearance is the minimum over
  obstacles, and box, capsule, sphere and cylinder distances match hand computations on the
  stretched planar arm.

The largest residual of each check is kept in :data:`RESIDUALS` and printed by
the end-of-run report (tests/conftest.py).
"""

from __future__ import annotations

import dataclasses
import logging
import zlib

import numpy as np
import pinocchio as pin
import pytest

from vffnull.dynamics.terms import TermsComputer
from vffnull.errors import ScenarioError
from vffnull.field import FieldParams, FieldResult, ForceField, law
from vffnull.field.force_field import _HULL_MARGIN
from vffnull.kernel import LAW_CONSTANTS, force_magnitude, select_pairs
from vffnull.model.robot import Robot
from vffnull.obstacles.obstacle import Obstacle
from vffnull.obstacles.trajectory import Trajectory

PARAMS = FieldParams(gamma=0.05, eta0=0.5, eta_min=0.02)
FD_STEP = 1e-6  # [rad] (central differences of U along a unit joint direction)
FD_BOUND = 1e-6
N_CONFIGS = 5
N_DIRECTIONS = 5

RESIDUALS: dict[str, dict[str, float]] = {}


def record(check: str, robot: str, value: float) -> None:
    """Keep the largest value of ``check`` on ``robot``."""
    row = RESIDUALS.setdefault(check, {})
    row[robot] = max(row.get(robot, 0.0), value)


def sphere(centre: list[float] | np.ndarray, radius: float = 0.1, name: str = "ball") -> Obstacle:
    """A static sphere."""
    return Obstacle(name, "sphere", Trajectory.constant(list(centre)), radius=radius)


def evaluate(
    robot: Robot, field: ForceField, q: np.ndarray, positions: np.ndarray | None = None
) -> FieldResult:
    """The field at q (obstacles at their t = 0 positions unless given)."""
    if positions is None:
        positions = np.array([o.position(0.0) for o in field.obstacles])
    data = robot.model.createData()
    pin.computeJointJacobians(robot.model, data, q)
    pin.framesForwardKinematics(robot.model, data, q)
    return field.compute(data, positions.reshape(-1, 3))


def potential(params: FieldParams, result: FieldResult) -> float:
    """U = sum of the pair potentials (all pairs; beyond eta0 they are zero)."""
    return float(sum(params.potential(float(e)) for e in result.eta.ravel()))


def frame_position(robot: Robot, q: np.ndarray, frame: str) -> np.ndarray:
    """World position of a frame [m]."""
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    return np.asarray(data.oMf[robot.model.getFrameId(frame)].translation).copy()


def gradient_residual(
    robot: Robot, field: ForceField, q: np.ndarray, rng: np.random.Generator
) -> float:
    """max over random unit directions d of |tau_e . d + dU/dq . d| / |tau_e|."""
    res = evaluate(robot, field, q)
    scale = float(np.linalg.norm(res.tau_e))
    assert scale > 0
    worst = 0.0
    for _ in range(N_DIRECTIONS):
        d = rng.standard_normal(robot.nv)
        d /= np.linalg.norm(d)
        u_plus = potential(
            field.params, evaluate(robot, field, pin.integrate(robot.model, q, FD_STEP * d))
        )
        u_minus = potential(
            field.params, evaluate(robot, field, pin.integrate(robot.model, q, -FD_STEP * d))
        )
        minus_dU = -(u_plus - u_minus) / (2 * FD_STEP)
        worst = max(worst, abs(float(res.tau_e @ d) - minus_dU) / scale)
    return worst


def placed_cases(
    robot: Robot, name: str, frames: tuple[str, ...], count: int, draw_states
) -> list[tuple[np.ndarray, ForceField]]:
    """Random configurations, each with a sphere near one of ``frames``: no pair within
    3 eta_min (so the potential is the unsaturated one along the differences), at least one
    active pair."""
    rng = np.random.default_rng(zlib.crc32(f"field-{name}".encode()))
    out = []
    for state in draw_states(robot, 4 * count, f"field-{name}"):
        frame = frames[int(rng.integers(len(frames)))]
        anchor = frame_position(robot, state.q, frame)
        offset = rng.standard_normal(3)
        if robot.task.dim == 2:
            offset[2] = 0.0
        centre = anchor + 0.35 * offset / np.linalg.norm(offset)
        field = ForceField(robot, [sphere(centre)], PARAMS)
        res = evaluate(robot, field, state.q)
        if np.min(res.eta) > 3 * PARAMS.eta_min and np.any(res.active):
            out.append((state.q, field))
        if len(out) == count:
            break
    assert len(out) == count
    return out


# --- the force law ---------------------------------------------------------------------------


@pytest.mark.parametrize("exact", [True, False])
def test_force_is_zero_at_and_beyond_eta0(exact: bool) -> None:
    p = FieldParams(gamma=0.05, eta0=0.5, eta_min=0.02, exact_gradient=exact)
    assert p.force_magnitude(p.eta0) == 0.0
    assert p.potential(p.eta0) == 0.0
    for eta in (p.eta0 * (1 + 1e-12), 0.6, 2.0, 1e3, np.inf):
        assert p.force_magnitude(eta) == 0.0
        assert p.potential(eta) == 0.0
    assert p.force_magnitude(p.eta0 * (1 - 1e-6)) > 0.0
    # continuous at eta0 too: the force decays to zero
    assert p.force_magnitude(p.eta0 * (1 - 1e-9)) < 1e-6 * p.force_magnitude(0.25)


@pytest.mark.parametrize("exact", [True, False])
def test_force_is_continuous_at_eta_min_with_the_default_f_max(exact: bool) -> None:
    p = FieldParams(gamma=0.05, eta0=0.5, eta_min=0.02, exact_gradient=exact)
    gain = p.gamma * (1 / p.eta_min - 1 / p.eta0)
    expected = gain / p.eta_min**2 if exact else gain
    assert p.saturation == pytest.approx(expected, rel=1e-14)
    below, above = (
        p.force_magnitude(p.eta_min * (1 - 1e-9)),
        p.force_magnitude(p.eta_min * (1 + 1e-9)),
    )
    assert below == p.saturation
    assert above == pytest.approx(below, rel=1e-7)
    assert p.force_magnitude(p.eta_min) == p.saturation
    for eta in (0.0, -0.05, 1e-6):
        assert p.force_magnitude(eta) == p.saturation


def test_explicit_f_max_saturates() -> None:
    p = FieldParams(gamma=0.05, eta0=0.5, eta_min=0.02, f_max=40.0)
    assert p.saturation == 40.0
    for eta in (0.02, 0.01, 0.0, -0.1):
        assert p.force_magnitude(eta) == 40.0
    eta = 0.15  # the law's force there is below f_max: the law itself
    assert p.force_magnitude(eta) == pytest.approx(0.05 * (1 / eta - 1 / 0.5) / eta**2)
    assert p.force_magnitude(eta) < 40.0
    with pytest.raises(ScenarioError):
        FieldParams(gamma=0.05, eta0=0.5, eta_min=0.02, f_max=0.0)
    with pytest.raises(ScenarioError):
        FieldParams(gamma=0.05, eta0=0.5, eta_min=0.6)


@pytest.mark.parametrize("exact", [True, False])
def test_an_f_max_below_the_law_caps_it_above_eta_min_too(exact: bool) -> None:
    """f_max is the paper's maximum repulsive force: with f_max below the law's force at
    eta_min, the force never exceeds f_max, equals the law where the law is below it, and never
    falls as the link nears the obstacle (the old law rose to 6000 N just above eta_min, then
    dropped to f_max below it)."""
    gamma = 0.05 if exact else 2.0
    p = FieldParams(gamma=gamma, eta0=0.5, eta_min=0.02, f_max=40.0, exact_gradient=exact)
    law = FieldParams(gamma=gamma, eta0=0.5, eta_min=0.02, exact_gradient=exact)
    assert law.force_magnitude(0.0201) > 40.0  # the case: the law exceeds f_max near eta_min
    eta = np.linspace(0.5, -0.05, 2001)  # from eta0 towards the obstacle, into it
    f = np.array([p.force_magnitude(float(e)) for e in eta])
    f_law = np.array([law.force_magnitude(float(e)) for e in eta])
    assert f.max() == 40.0
    np.testing.assert_array_equal(f, np.minimum(f_law, 40.0))
    assert np.all(np.diff(f) >= 0.0)  # non-decreasing as eta falls
    above = (eta > 0.02) & (f_law < 40.0)
    assert above.sum() > 100 and np.array_equal(f[above], f_law[above])


@pytest.mark.parametrize(
    "params",
    [
        FieldParams(gamma=0.05, eta0=0.5, eta_min=0.02),
        FieldParams(gamma=0.05, eta0=0.5, eta_min=0.02, exact_gradient=False),
        FieldParams(gamma=0.05, eta0=0.5, eta_min=0.02, f_max=40.0),
        FieldParams(gamma=0.05, eta0=0.5, eta_min=0.02, enabled=False),
    ],
    ids=["exact", "printed", "f_max", "disabled"],
)
def test_compiled_force_law_is_the_reference_law(params: FieldParams, planar: Robot) -> None:
    """The step's compiled magnitudes equal FieldParams.force_magnitude, bit for bit."""
    eta = np.concatenate(([-0.1, 0.0, 0.02, 0.5, 0.5000001, 3.0], np.linspace(0.001, 0.6, 997)))
    G = eta.size
    ptr = np.arange(G + 1, dtype=np.int64)
    best, mags = np.empty(G), np.empty(G)
    best_k, active = np.empty(G, dtype=np.int64), np.empty(G, dtype=np.int64)
    state = np.empty(G, dtype=np.int8)
    consts = ForceField(planar, [], params)._consts
    # mode 0: every group is read (as without deferral), so every magnitude is computed
    k = select_pairs(eta, ptr, np.ones(G, bool), consts, 0, best, best_k, state, active, mags)
    assert k == G and np.array_equal(best, eta) and np.array_equal(active, np.arange(G))
    expected = np.array([params.force_magnitude(float(e)) for e in eta])
    assert np.array_equal(mags, expected)
    assert (np.count_nonzero(mags) > 800) == params.enabled
    # mode 1 reads only the pairs within eta0 (all of them, enabled or not: their force may be 0)
    k = select_pairs(eta, ptr, np.ones(G, bool), consts, 1, best, best_k, state, active, mags)
    assert np.array_equal(active[:k], np.flatnonzero(eta <= params.eta0))


@pytest.mark.parametrize("f_max", [None, 40.0])
@pytest.mark.parametrize("exact", [True, False])
def test_the_law_is_stated_once(exact: bool, f_max: float | None) -> None:
    """FieldParams and the law module evaluate the compiled law, with the constants in the
    order the kernel reads them (read-only)."""
    p = FieldParams(gamma=0.05, eta0=0.5, eta_min=0.02, f_max=f_max, exact_gradient=exact)
    consts = p.constants
    assert not consts.flags.writeable and p.constants is consts
    assert dict(zip(LAW_CONSTANTS, consts.tolist(), strict=True)) == {
        "gamma": 0.05,
        "eta0": 0.5,
        "eta_min": 0.02,
        "f_sat": p.saturation,
        "exact": float(exact),
        "enabled": 1.0,
    }
    gain = 0.05 * (1 / 0.02 - 1 / 0.5)
    default = gain / 0.02**2 if exact else gain
    assert p.saturation == pytest.approx(f_max if f_max is not None else default, rel=1e-14)
    for eta in (-0.1, 0.0, 0.01, 0.02, 0.1, 0.3, 0.5, 0.7, np.inf):
        assert p.force_magnitude(eta) == force_magnitude(eta, consts)
        assert p.force_magnitude(eta) == law.force_magnitude(eta, consts)
    for eta in (0.03, 0.1, 0.5, 0.7, np.inf):
        assert p.potential(eta) == law.potential(eta, 0.05, 0.5)


def test_printed_law_with_exact_gradient_false() -> None:
    exact = FieldParams(gamma=0.05, eta0=0.5, eta_min=0.02)
    printed = FieldParams(gamma=0.05, eta0=0.5, eta_min=0.02, exact_gradient=False)
    for eta in np.linspace(0.03, 0.49, 12):
        gain = 0.05 * (1 / eta - 1 / 0.5)
        assert printed.force_magnitude(eta) == pytest.approx(gain, rel=1e-14)
        assert exact.force_magnitude(eta) == pytest.approx(gain / eta**2, rel=1e-14)


def test_disabled_field_has_no_force() -> None:
    p = FieldParams(gamma=0.05, eta0=0.5, eta_min=0.02, enabled=False)
    for eta in (-0.1, 0.0, 0.01, 0.1, 0.4, 1.0):
        assert p.force_magnitude(eta) == 0.0


def test_force_is_minus_dU_deta() -> None:
    p = PARAMS
    worst = 0.0
    for eta in np.linspace(p.eta_min * 1.01, p.eta0 * 0.99, 40):
        h = 1e-6 * eta
        fd = -(p.potential(eta + h) - p.potential(eta - h)) / (2 * h)
        worst = max(worst, abs(fd - p.force_magnitude(eta)) / p.force_magnitude(eta))
    record("|f| = -dU/deta", "law", worst)
    assert worst < 1e-6


# --- the joint torque ------------------------------------------------------------------------


def test_tau_e_is_minus_grad_U_planar(planar: Robot, draw_states) -> None:
    cases = placed_cases(planar, "planar", ("link2", "link3", "link4"), N_CONFIGS, draw_states)
    rng = np.random.default_rng(1)
    worst = max(gradient_residual(planar, field, q, rng) for q, field in cases)
    record("tau_e = -dU/dq", "planar", worst)
    assert worst < FD_BOUND


def test_tau_e_is_minus_grad_U_panda(panda: Robot, draw_states) -> None:
    frames = ("panda_link3", "panda_link4", "panda_link5", "panda_link7")
    cases = placed_cases(panda, "panda", frames, N_CONFIGS, draw_states)
    rng = np.random.default_rng(2)
    worst = max(gradient_residual(panda, field, q, rng) for q, field in cases)
    record("tau_e = -dU/dq", "panda", worst)
    assert worst < FD_BOUND


def test_tau_e_is_minus_grad_U_on_the_controllers_data(planar: Robot) -> None:
    """The field reads the same placements and Jacobians from the controller's terms pass."""
    q = planar.configuration([np.pi / 4, 0.0, -np.pi / 2, 0.0])
    field = ForceField(planar, [sphere([1.8, 1.5, 0.0])], PARAMS)
    tc = TermsComputer(planar)
    tc.compute(q, np.array([0.3, -0.2, 0.5, 0.1]))
    from_terms = field.compute(tc.data, np.array([[1.8, 1.5, 0.0]]))
    direct = evaluate(planar, field, q)
    np.testing.assert_allclose(from_terms.tau_e, direct.tau_e, rtol=1e-13, atol=0)
    np.testing.assert_allclose(from_terms.eta, direct.eta, rtol=1e-13, atol=0)


def step_along_tau_e(
    robot: Robot, field: ForceField, q: np.ndarray, eps: float = 1e-4
) -> tuple[FieldResult, FieldResult]:
    """The field at q and after the joint step eps tau_e / |tau_e| [rad]."""
    before = evaluate(robot, field, q)
    d = before.tau_e / np.linalg.norm(before.tau_e)
    return before, evaluate(robot, field, pin.integrate(robot.model, q, eps * d))


def test_step_along_tau_e_increases_the_single_active_eta(planar: Robot) -> None:
    q = planar.configuration([np.pi / 4, 0.0, -np.pi / 2, 0.0])
    # a sphere 0.25 m beside the middle of link 4 (from (2.12, 0.71) to (2.83, 0))
    mid = np.array([2.475, 0.354, 0.0])
    centre = mid + 0.25 * np.array([1.0, 1.0, 0.0]) / np.sqrt(2)
    field = ForceField(planar, [sphere(centre, 0.05)], FieldParams(0.05, 0.3, 0.02))
    before, after = step_along_tau_e(planar, field, q)
    assert before.active[:, 0].tolist() == [False, False, False, True]
    assert after.eta[3, 0] > before.eta[3, 0]
    record(
        "step along tau_e: smallest d eta (single)", "planar", after.eta[3, 0] - before.eta[3, 0]
    )


def active_gradients(
    robot: Robot, field: ForceField, q: np.ndarray, res: FieldResult
) -> np.ndarray:
    """The joint-space gradients d eta_i / dq = J_i^T n_i of the active pairs, (A, n)."""
    data = robot.model.createData()
    pin.computeJointJacobians(robot.model, data, q)
    pin.framesForwardKinematics(robot.model, data, q)
    rows = [
        field.point_jacobian(data, int(i), res.witness_link[i, o]).T @ res.normal[i, o]
        for i, o in zip(*np.nonzero(res.active), strict=True)
    ]
    return np.array(rows)


def several_pairs(robot: Robot, name: str) -> tuple[np.ndarray, ForceField]:
    """A configuration and a sphere with several active pairs whose gradients agree."""
    if name == "planar":
        q = robot.configuration([np.pi / 4, 0.0, -np.pi / 2, 0.0])
        obstacles = [sphere([1.0, 1.3, 0.0])]  # beside links 2 and 3, closer to link 2
    else:
        q = robot.configuration([0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8])
        obstacles = [
            sphere(frame_position(robot, q, "panda_link4") + np.array([0.0, 0.2, 0.1]), 0.08)
        ]
    return q, ForceField(robot, obstacles, FieldParams(0.01, 0.3, 0.02))


@pytest.mark.parametrize("name", ["planar", "panda"])
def test_step_along_tau_e_increases_every_active_eta(name: str, request) -> None:
    robot: Robot = request.getfixturevalue(name)
    q, field = several_pairs(robot, name)
    eps = 1e-4
    before, after = step_along_tau_e(robot, field, q, eps)
    active = before.active
    assert active.sum() >= (2 if name == "planar" else 4)
    gains = (after.eta - before.eta)[active]
    record("step along tau_e: smallest d eta (several)", name, float(gains.min()))
    assert np.all(gains > 0), gains
    # to first order, d eta_i = eps g_i . tau_e / |tau_e| with g_i = J_i^T n_i
    G = active_gradients(robot, field, q, before)
    predicted = eps * G @ before.tau_e / np.linalg.norm(before.tau_e)
    np.testing.assert_allclose(gains, predicted, rtol=0, atol=1e-2 * np.abs(predicted).max())
    assert potential(field.params, after) < potential(field.params, before)


def test_step_along_tau_e_with_conflicting_gradients(planar: Robot) -> None:
    """tau_e = -dU/dq, so a step along it always lowers U; but with several active pairs an
    individual eta_i grows only if g_i . tau_e > 0. Two spheres, one beside the knee between
    links 2 and 3 and one beside link 4, push in conflicting directions: link 2's distance
    shrinks (to first order exactly as g_2 . tau_e predicts) while U decreases."""
    q = planar.configuration([np.pi / 4, 0.0, -np.pi / 2, 0.0])
    obstacles = [sphere([1.8, 1.5, 0.0]), sphere([2.7, 0.6, 0.0], 0.05, "ball2")]
    field = ForceField(planar, obstacles, FieldParams(0.01, 0.3, 0.02))
    eps = 1e-4
    before, after = step_along_tau_e(planar, field, q, eps)
    active = before.active
    assert active.sum() == 3
    G = active_gradients(planar, field, q, before)
    predicted = eps * G @ before.tau_e / np.linalg.norm(before.tau_e)
    gains = (after.eta - before.eta)[active]
    np.testing.assert_allclose(gains, predicted, rtol=0, atol=1e-2 * np.abs(predicted).max())
    assert gains.min() < 0 < gains.max()
    assert potential(field.params, after) < potential(field.params, before)


# --- contact ---------------------------------------------------------------------------------


def test_contact_gets_the_saturated_force_and_a_warning(
    planar: Robot, caplog: pytest.LogCaptureFixture
) -> None:
    q = planar.configuration([0.0, 0.0, 0.0, 0.0])  # links along x, link 3 spans x in [2, 3]
    centre = np.array([2.5, 0.03, 0.0])  # sphere of radius 0.1 overlapping link 3's cylinder
    params = FieldParams(gamma=0.05, eta0=0.5, eta_min=0.02, f_max=50.0)
    field = ForceField(planar, [sphere(centre)], params)
    with caplog.at_level(logging.WARNING, logger="vffnull.field"):
        res = evaluate(planar, field, q)
    assert res.eta[2, 0] < 0.0
    assert np.all(np.isfinite(res.force)) and np.all(np.isfinite(res.tau_e))
    assert np.linalg.norm(res.force[2, 0]) == pytest.approx(50.0, rel=1e-12)
    # the force pushes link 3 out of the sphere: from the centre towards link 3's axis (-y)
    axis_point = np.array([2.5, 0.0, 0.0])
    direction = (axis_point - centre) / np.linalg.norm(axis_point - centre)
    np.testing.assert_allclose(res.force[2, 0] / 50.0, direction, atol=1e-6)
    messages = [r.getMessage() for r in caplog.records if r.levelno == logging.WARNING]
    assert len(messages) == 1, messages
    assert "link3" in messages[0] and "contact" in messages[0] and "ball" in messages[0]
    # reported once per pair, not at every step
    caplog.clear()
    with caplog.at_level(logging.WARNING, logger="vffnull.field"):
        evaluate(planar, field, q)
    assert not caplog.records
    # default f_max: the force at eta_min
    field = ForceField(planar, [sphere(centre)], PARAMS)
    res = evaluate(planar, field, q)
    assert np.linalg.norm(res.force[2, 0]) == pytest.approx(PARAMS.saturation, rel=1e-12)


# --- geometry --------------------------------------------------------------------------------


def test_force_points_from_the_obstacle_to_the_link(planar: Robot, panda: Robot) -> None:
    cases = [
        (planar, planar.configuration([np.pi / 4, 0.0, -np.pi / 2, 0.0]), [1.8, 1.5, 0.0]),
        (planar, planar.configuration([np.pi / 4, 0.0, -np.pi / 2, 0.0]), [1.0, 1.3, 0.0]),
    ]
    q_panda = panda.configuration([0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8])
    cases.append(
        (panda, q_panda, frame_position(panda, q_panda, "panda_link4") + np.array([0, 0.3, 0]))
    )
    for robot, q, centre in cases:
        radius = 0.08
        field = ForceField(robot, [sphere(centre, radius)], FieldParams(0.01, 0.4, 0.02))
        res = evaluate(robot, field, q)
        assert np.any(res.active)
        for i in np.flatnonzero(res.active[:, 0]):
            n = res.normal[i, 0]
            p_link, p_obs = res.witness_link[i, 0], res.witness_obstacle[i, 0]
            assert np.linalg.norm(n) == pytest.approx(1.0, abs=1e-9)
            gap = p_link - p_obs
            assert np.linalg.norm(gap) == pytest.approx(res.eta[i, 0], abs=1e-9)
            np.testing.assert_allclose(n, gap / np.linalg.norm(gap), atol=1e-7)
            # the sphere's witness point lies on its surface along the normal
            np.testing.assert_allclose(p_obs, np.asarray(centre) + radius * n, atol=1e-9)
            f = res.force[i, 0]
            assert f @ (p_link - np.asarray(centre)) > 0.0
            assert np.linalg.norm(f) == pytest.approx(
                field.params.force_magnitude(res.eta[i, 0]), rel=1e-12
            )


def test_shapes_against_hand_computation(planar: Robot) -> None:
    """The stretched planar arm: links are cylinders of radius 0.05 along x, link k spans
    x in [k - 1, k]."""
    q = planar.configuration([0.0, 0.0, 0.0, 0.0])
    obstacles = [
        Obstacle("box", "box", Trajectory.constant([1.5, 0.5, 0.0]), size=(0.2, 0.4, 0.3)),
        Obstacle(
            "capsule", "capsule", Trajectory.constant([2.5, -0.6, 0.0]), radius=0.1, length=0.4
        ),
        sphere([1.5, 0.5, 0.0], 0.1),
        Obstacle("disk", "cylinder", Trajectory.constant([3.5, 0.5, 0.0]), radius=0.2, length=0.5),
    ]
    field = ForceField(planar, obstacles, FieldParams(0.05, 0.8, 0.02))
    res = evaluate(planar, field, q)
    assert np.all(np.isfinite(res.eta)) and np.all(res.eta > 0)
    r = 0.05
    # box: its face y = 0.3 above link 2's side (y = r); links 1 and 3 reach it at an edge
    box_corner = np.hypot(0.4, 0.3 - r)
    expected = {
        (1, 0): 0.3 - r,
        (0, 0): box_corner,
        (2, 0): box_corner,
        (3, 0): np.hypot(1.4, 0.3 - r),
        (2, 1): 0.6 - 0.1 - r,  # capsule beside link 3
        (1, 1): np.hypot(0.5, 0.6 - r) - 0.1,  # capsule to link 2's end rim
        (1, 2): 0.5 - 0.1 - r,  # sphere above link 2
        (3, 3): 0.5 - 0.2 - r,  # disk above link 4
    }
    worst = 0.0
    for (link, obs), value in expected.items():
        worst = max(worst, abs(res.eta[link, obs] - value))
    record("shapes vs hand computation [m]", "planar", worst)
    assert worst < 1e-5
    # the box's witness point is on its face, the force along +y pushes link 2 away (down)
    assert res.witness_obstacle[1, 0][1] == pytest.approx(0.3, abs=1e-6)
    np.testing.assert_allclose(res.normal[1, 0], [0.0, -1.0, 0.0], atol=1e-6)


def test_clearance_is_the_minimum_over_obstacles(planar: Robot) -> None:
    q = planar.configuration([np.pi / 4, 0.0, -np.pi / 2, 0.0])
    obstacles = [
        sphere([1.8, 1.5, 0.0]),
        Obstacle("box", "box", Trajectory.constant([0.3, 1.0, 0.0]), size=(0.2, 0.2, 0.2)),
        Obstacle(
            "capsule", "capsule", Trajectory.constant([2.9, 0.8, 0.0]), radius=0.1, length=0.3
        ),
    ]
    field = ForceField(planar, obstacles, PARAMS)
    res = evaluate(planar, field, q)
    assert res.eta.shape == (4, 3)
    np.testing.assert_array_equal(res.clearance, res.eta.min(axis=1))
    # each obstacle is the nearest one of some link
    assert set(np.argmin(res.eta, axis=1).tolist()) == {0, 1, 2}
    # one obstacle alone gives that obstacle's distances
    for o, obs in enumerate(obstacles):
        alone = evaluate(planar, ForceField(planar, [obs], PARAMS), q)
        np.testing.assert_allclose(alone.eta[:, 0], res.eta[:, o], rtol=1e-12)
    # no obstacle: infinite clearance, no torque
    empty = evaluate(planar, ForceField(planar, [], PARAMS), q, np.zeros((0, 3)))
    assert np.all(np.isinf(empty.clearance)) and not np.any(empty.tau_e)


def test_convex_hull_meshes_bound_the_mesh_distances(panda: Robot, draw_states) -> None:
    """meshes = "convex_hull": a lower bound of the mesh distance, and close to it for the
    Panda's (nearly convex) collision meshes; only hulls are queried, none is deferred.

    "Lower bound" up to 1e-6 m, the margin the deferral of mesh distances relies on (the hull's
    GJK and the mesh's BVH distance differ by up to ~5e-7 m); pairs closer than 1 mm are left
    out: there the solvers' errors reach ~1e-5 m.
    """
    ball = [Obstacle("ball", "sphere", Trajectory.constant([0, 0, 0]), radius=0.06)]
    params = FieldParams(gamma=0.01, eta0=0.25, eta_min=0.01)
    exact = ForceField(panda, ball, params)
    hull = ForceField(panda, ball, dataclasses.replace(params, meshes="convex_hull"))
    assert not hull._bounded and exact._bounded
    rng = np.random.default_rng(zlib.crc32(b"hull-bound"))
    data = panda.model.createData()
    gaps = []
    for state in draw_states(panda, 60, "hull-bound"):
        q = state.q
        pin.computeJointJacobians(panda.model, data, q)
        centre = rng.uniform([-0.6, -0.6, 0.0], [0.6, 0.6, 1.0])[None, :]
        e_mesh = exact.compute(data, centre).eta[:, 0]
        lazy = hull.compute(data, centre, q=q)
        assert lazy.n_bounded == 0
        e_hull = lazy.eta[:, 0]
        apart = e_mesh > 1e-3
        gaps += list(e_mesh[apart] - e_hull[apart])
    gap = np.array(gaps)
    record("mesh - hull distance, max [m]", "panda", float(gap.max()))
    assert len(gap) > 300
    assert gap.min() > -_HULL_MARGIN and gap.max() < 1e-4
