"""The field's results: honest records, exact deferred distances, checked inputs.

- ``tau_e`` and every array of :meth:`FieldResult.arrays` are read-only and share no memory
  with the field's own arrays (scratch, constants, masks) nor with the next result's;
  ``arrays()`` is computed once and the properties read it;
- a result read after the field computed later steps (and after the caller changed the
  arrays it passed in) gives the numbers of a result read at once, bit for bit;
- a deferred mesh distance that turns out to be within eta0 (a convex hull that was not a
  lower bound) is reported by one warning naming the link and the mesh, with the exact
  distance and a zero force: the step's torque did not include it;
- ``obstacle_positions`` of the wrong shape or not finite raise a StateError naming the
  argument, the shape found and the shape expected, and the obstacles;
- the result's module does not import the field's, and the kernel imports nothing of vffnull.
"""

from __future__ import annotations

import ast
import logging
import zlib
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import vffnull
from vffnull.errors import StateError, VffnullError
from vffnull.field import FieldArrays, FieldParams, FieldResult, ForceField, force_field
from vffnull.field.pairs import ACTIVE, BOUND
from vffnull.model.robot import Robot
from vffnull.obstacles.obstacle import Obstacle
from vffnull.obstacles.trajectory import Trajectory

ROOT = Path(__file__).resolve().parent.parent
SRC = ROOT / "src" / "vffnull"
ARRAY_KEYS = ("eta", "witness_link", "witness_obstacle", "normal", "force", "clearance")
# exact meshes with eta0 = 0.25 m: some pairs are within eta0, others deferred (hull bound)
PARAMS = FieldParams(gamma=0.01, eta0=0.25, eta_min=0.01)


def ball(name: str = "ball", radius: float = 0.06) -> Obstacle:
    return Obstacle(name, "sphere", Trajectory.constant([0.0, 0.0, 0.0]), radius=radius)


def near(robot: Robot, q: np.ndarray, frame: str, rng: np.random.Generator) -> np.ndarray:
    """A point 0.15-0.3 m from a frame of the arm [m], (3,)."""
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    offset = rng.standard_normal(3)
    anchor = data.oMf[robot.model.getFrameId(frame)].translation
    return anchor + rng.uniform(0.15, 0.3) * offset / np.linalg.norm(offset)


def cases(robot: Robot, draw_states, count: int, seed: str) -> list[tuple[np.ndarray, np.ndarray]]:
    """(q, obstacle positions (1, 3)) near the Panda's elbow."""
    rng = np.random.default_rng(zlib.crc32(seed.encode()))
    return [
        (s.q, near(robot, s.q, "panda_link4", rng)[None, :])
        for s in draw_states(robot, count, seed)
    ]


def data_at(robot: Robot, q: np.ndarray) -> pin.Data:
    data = robot.model.createData()
    pin.computeJointJacobians(robot.model, data, q)
    return data


def own_arrays(obj: object, depth: int = 2) -> list[np.ndarray]:
    """The numpy arrays an object holds (in attributes, tuples and lists), a few levels down."""
    out: list[np.ndarray] = []
    values = list(vars(obj).values()) if hasattr(obj, "__dict__") else []
    for value in values:
        if isinstance(value, np.ndarray):
            out.append(value)
        elif isinstance(value, tuple | list):
            out += [v for v in value if isinstance(v, np.ndarray)]
        elif depth and hasattr(value, "__dict__") and not isinstance(value, type):
            out += own_arrays(value, depth - 1)
    return out


def test_tau_e_and_arrays_are_read_only_and_their_own(panda: Robot, draw_states) -> None:
    field = ForceField(panda, [ball()], PARAMS)
    state = [*own_arrays(field), field.params.constants]
    assert len(state) >= 6  # scratch, constants, support masks, ...
    previous: list[np.ndarray] = []
    for q, centre in cases(panda, draw_states, 4, "result-own"):
        data = data_at(panda, q)
        for result in (field.compute(data, centre, q=q), field.compute(data, centre)):
            mine = [result.tau_e, *(getattr(result.arrays(), k) for k in ARRAY_KEYS)]
            for a in mine:
                assert not a.flags.writeable
                assert not any(np.shares_memory(a, b) for b in state)
                assert not any(np.shares_memory(a, b) for b in previous)
            with pytest.raises(ValueError, match="read-only"):
                result.tau_e[0] = np.nan
            previous = mine


def test_arrays_are_computed_once_and_the_properties_read_them(panda: Robot, draw_states):
    field = ForceField(panda, [ball()], PARAMS)
    q, centre = cases(panda, draw_states, 1, "result-once")[0]
    result = field.compute(data_at(panda, q), centre, q=q)
    assert isinstance(result, FieldResult)
    arrays = result.arrays()
    assert isinstance(arrays, FieldArrays)
    assert result.arrays() is arrays
    for key in ARRAY_KEYS:
        assert getattr(result, key) is getattr(arrays, key)
    # what the result computes anew is the caller's to change
    active = result.active
    active[...] = True
    assert not np.array_equal(result.active, active)
    bound = result.clearance_lower_bound()
    bound[...] = np.nan
    assert np.all(np.isfinite(result.clearance_lower_bound()))
    states = result.pair_states()
    states[...] = -1
    assert np.all(result.pair_states() >= 0)


def test_deferred_arrays_do_not_change_after_later_steps(panda: Robot, draw_states) -> None:
    """Results read late (after other steps, and after the caller reused its input arrays)
    equal results read at once, bit for bit; so do their exact link clearances."""
    field = ForceField(panda, [ball()], PARAMS)
    now, late = [], []
    for q, centre in cases(panda, draw_states, 6, "result-late"):
        data = data_at(panda, q)
        q_in, centre_in = q.copy(), centre.copy()
        lazy = field.compute(data, centre_in, q=q_in)
        assert lazy.n_bounded > 0 or np.any(lazy.pair_states() != ACTIVE)
        late.append(lazy)
        q_in[:] = 0.0  # the caller reuses its arrays
        centre_in[:] = 10.0
        now.append(field.compute(data, centre, q=q).arrays())
    for q, centre in cases(panda, draw_states, 6, "result-between"):
        field.compute(data_at(panda, q), centre, q=q).arrays()  # later steps, read
    for lazy, ref in zip(late, now, strict=True):
        for i in range(field.n_links):
            assert lazy.link_clearance(i) == ref.clearance[i]
        arrays = lazy.arrays()
        for key in ARRAY_KEYS:
            assert np.array_equal(getattr(arrays, key), getattr(ref, key)), key
    assert sum(r.n_resolved for r in late) > 0


def test_a_deferred_pair_within_eta0_is_reported_not_fatal(
    panda: Robot, draw_states, monkeypatch: pytest.MonkeyPatch, caplog: pytest.LogCaptureFixture
) -> None:
    """With a hull margin that makes every hull bound "prove" its mesh beyond eta0, pairs
    within eta0 are deferred: reading them warns once per mesh, gives the exact distance and
    a zero force, and the step's torque is the one without them."""
    field = ForceField(panda, [ball()], PARAMS)
    q, centre = next(
        (q, c)
        for q, c in cases(panda, draw_states, 10, "result-hull")
        if np.any(field.compute(data_at(panda, q), c).active)
    )
    data = data_at(panda, q)
    exact = field.compute(data, centre)
    monkeypatch.setattr(force_field, "_HULL_MARGIN", -10.0)
    with caplog.at_level(logging.WARNING, logger="vffnull.field"):
        lazy = field.compute(data, centre, q=q)
        bounded = lazy.pair_states() == BOUND  # (one obstacle: g = link)
        inside = np.flatnonzero(bounded & exact.active[:, 0])
        assert inside.size  # some pairs within eta0 were deferred
        assert not caplog.records
        arrays = lazy.arrays()
    # the step's torque is that of the pairs it did not defer
    expected = np.zeros(panda.nv)
    for i in np.flatnonzero(exact.active[:, 0] & ~bounded):
        J = field.point_jacobian(data, int(i), exact.witness_link[i, 0])
        expected += J.T @ exact.force[i, 0]
    np.testing.assert_allclose(lazy.tau_e, expected, rtol=0, atol=1e-12 * np.abs(expected).max())
    assert not np.allclose(lazy.tau_e, exact.tau_e)
    # the deferred pairs: exact distances, zero forces, one warning each
    np.testing.assert_array_equal(arrays.eta, exact.eta)
    assert not np.any(arrays.force[bounded])
    messages = [r.getMessage() for r in caplog.records if r.levelno == logging.WARNING]
    assert len(messages) == inside.size, messages
    for i in inside:
        link = field.link_names[i]
        assert any(link in m and "mesh" in m and "within eta0" in m for m in messages), link
    assert all("computed without this pair" in m for m in messages)
    # once per mesh and obstacle
    caplog.clear()
    with caplog.at_level(logging.WARNING, logger="vffnull.field"):
        field.compute(data, centre, q=q).arrays()
    assert not caplog.records


@pytest.mark.parametrize(
    ("positions", "found"),
    [
        (np.zeros((0, 3)), "(0, 3)"),
        (np.zeros(3), "(3,)"),
        (np.zeros((2, 3)), "(2, 3)"),
        (np.zeros((1, 2)), "(1, 2)"),
        ([[0.0, 1.0], [2.0]], "not an array of numbers"),
    ],
)
def test_obstacle_positions_of_the_wrong_shape_are_refused(
    planar: Robot, positions: object, found: str
) -> None:
    field = ForceField(planar, [ball("disk")], PARAMS)
    data = data_at(planar, planar.neutral())
    with pytest.raises(StateError) as info:
        field.compute(data, positions)  # type: ignore[arg-type]
    message = str(info.value)
    assert isinstance(info.value, VffnullError)
    assert "obstacle_positions" in message and found in message
    assert "(1, 3)" in message and "disk" in message


def test_non_finite_obstacle_positions_are_refused(planar: Robot) -> None:
    field = ForceField(planar, [ball("a"), ball("b")], PARAMS)
    data = data_at(planar, planar.neutral())
    for bad in (np.nan, np.inf, -np.inf):
        positions = np.array([[1.0, 1.0, 0.0], [2.0, bad, 0.0]])
        with pytest.raises(StateError, match=r"obstacle_positions is not finite .* b:"):
            field.compute(data, positions)
    # finite entries beyond POSITION_MAX are refused (coal's squared distances overflow from
    # about 1e150 m, and every link would seem in contact), naming the obstacle
    for far in (1e308, 2e6):
        huge = np.array([[far, far, 0.0], [3.0, 3.0, 0.0]])
        with pytest.raises(StateError, match=r"coordinate beyond ±1e\+06 m for obstacle\(s\) a:"):
            field.compute(data, huge)
    # within it, however far from the links
    clear = field.compute(data, np.array([[9e5, -9e5, 0.0], [3.0, 3.0, 0.0]]))
    assert np.isfinite(clear.tau_e).all() and clear.eta[0, 0] > 1e5
    # no obstacle: (0, 3) is the expected shape
    alone = ForceField(planar, [], PARAMS)
    assert not np.any(alone.compute(data, np.zeros((0, 3))).tau_e)
    with pytest.raises(StateError, match=r"shape \(1, 3\), expected \(0, 3\)"):
        alone.compute(data, np.zeros((1, 3)))


def test_the_controller_reports_wrong_obstacle_positions() -> None:
    """The user's own loop (README): a scenario with one obstacle, stepped without any."""
    run = vffnull.build_run(vffnull.load_scenario(ROOT / "scenarios" / "panda_sphere.toml"))
    zero = np.zeros(run.robot.task.dim)
    v = np.zeros(run.robot.nv)
    with pytest.raises(StateError, match=r"obstacle_positions has shape \(0, 3\), expected"):
        run.controller.step(run.q0, v, zero, zero, zero, np.zeros((0, 3)))


def imports(path: Path) -> set[str]:
    """Every module a file imports (at module level, in functions, under TYPE_CHECKING)."""
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module:
            out.add(node.module)
            out |= {f"{node.module}.{a.name}" for a in node.names}
        elif isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
    return out


def test_the_result_does_not_import_the_field_and_the_kernel_imports_no_vffnull() -> None:
    for name in ("result", "pairs", "deferred", "law", "params", "positions", "geometry"):
        assert "vffnull.field.force_field" not in imports(SRC / "field" / f"{name}.py"), name
    for name in ("result", "pairs"):
        assert "vffnull.field.deferred" not in imports(SRC / "field" / f"{name}.py"), name
    for module in imports(SRC / "kernel" / "field.py"):
        assert not module.startswith("vffnull"), module
