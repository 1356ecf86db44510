"""The documented Python API: the README's examples run, results cannot reach the controller's
state, and bad arguments get errors that name them.

- every ``<!-- example: NAME -->`` block of README.md runs (from the repository's root) and
  does what its text says;
- scribbling NaN into every writeable array reachable from each step's result leaves the next
  torques bit-identical to those of an untouched controller (paper_case1 and panda_sphere);
- ``Controller.step`` refuses references and obstacle arrays of the wrong shape or with
  non-finite entries with a :class:`vffnull.StateError` naming the argument, the shape found
  and the shape expected.
"""

from __future__ import annotations

import contextlib
import dataclasses
import io
import os
import re
import warnings
from pathlib import Path

import numpy as np
import pytest

import vffnull
from vffnull.bench.command import capture_states
from vffnull.errors import StateError

ROOT = Path(__file__).resolve().parent.parent


def readme_example(name: str) -> str:
    text = (ROOT / "README.md").read_text()
    match = re.search(rf"<!-- example: {name} -->\n```python\n(.*?)```", text, re.S)
    assert match, f"README.md has no example {name!r}"
    return match.group(1)


def run_example(name: str) -> tuple[dict[str, object], str]:
    namespace: dict[str, object] = {"__name__": f"readme_{name}"}
    out = io.StringIO()
    cwd = os.getcwd()
    os.chdir(ROOT)
    try:
        with contextlib.redirect_stdout(out):
            exec(compile(readme_example(name), f"README.md:{name}", "exec"), namespace)
    finally:
        os.chdir(cwd)
    return namespace, out.getvalue()


def test_readme_run_example() -> None:
    ns, printed = run_example("run")
    summary = ns["out"].summary  # type: ignore[attr-defined]
    assert summary["status"] == "ok"
    assert printed.split() == [
        str(summary["max_tracking_error_after_settle_m"]),
        str(summary["min_clearance_m"]),
    ]


def test_readme_own_loop_example() -> None:
    ns, printed = run_example("own-loop")
    step = ns["step"]
    assert isinstance(step, vffnull.ControllerStep)
    error = float(np.linalg.norm(step.torque.e))
    # 0.5 s of panda_sphere: the tip is still converging but near its set point
    assert error < 0.05
    assert f"tip error [m] {error}" in printed
    assert step.field is not None and np.isfinite(step.field.clearance.min())


def test_readme_custom_term_example() -> None:
    ns, printed = run_example("custom-term")
    out = ns["out"]
    summary = out.summary  # type: ignore[attr-defined]
    assert summary["status"] == "ok"
    assert summary["final_tracking_error_m"] < 1e-3
    assert summary["max_task_leakage"] < 1e-9
    # the term acts, and only through the null space
    run = out.run  # type: ignore[attr-defined]
    c = run.controller
    assert c.term_names == ("impedance", "field", "joint_damping")
    q, v = run.q0, np.array([0.5, -0.2, 0.1, 0.3])
    x = run.scenario.reference.evaluate(0.0)
    step = c.step(q, v, *x, np.zeros((len(run.obstacles), 3)) + 10.0)
    share = step.torque.term_torque("joint_damping")
    assert np.max(np.abs(share)) > 1e-3
    accel = step.terms.J @ step.terms.Minv @ share
    assert np.max(np.abs(accel)) < 1e-12 * np.max(np.abs(share))
    assert printed.split()[0] == str(summary["final_tracking_error_m"])


def reachable_arrays(obj: object, depth: int = 0) -> list[np.ndarray]:
    """Every ndarray reachable from a result through its public attributes and properties."""
    if depth > 4:
        return []
    if isinstance(obj, np.ndarray):
        return [obj]
    if isinstance(obj, tuple | list):
        return [a for item in obj for a in reachable_arrays(item, depth + 1)]
    if isinstance(obj, dict) or type(obj).__name__ == "mappingproxy":
        return [a for item in obj.values() for a in reachable_arrays(item, depth + 1)]  # type: ignore[attr-defined]
    if not (dataclasses.is_dataclass(obj) or hasattr(obj, "_fields")):
        return []
    out = []
    for name in dir(obj):
        if name.startswith("_"):
            continue
        try:
            value = getattr(obj, name)
        except Exception:  # a property that needs an argument or state
            continue
        if callable(value) and not isinstance(value, np.ndarray):
            if name == "arrays":  # the field's explicit materialisation
                value = value()
            else:
                continue
        out += reachable_arrays(value, depth + 1)
    return out


@pytest.mark.parametrize("name", ["planar_4dof", "panda"])
def test_scribbling_on_results_leaves_the_controller_unchanged(name: str) -> None:
    from vffnull.bench.command import load_bench_run

    states = capture_states(name)[:40]
    touched = load_bench_run(name).controller
    clean = load_bench_run(name).controller
    scribbled = 0
    for s in states:
        args = (s.q, s.v, s.x_r, s.dx_r, s.ddx_r, s.positions, None, s.t)
        a = touched.step(*args)
        b = clean.step(*args)
        assert np.array_equal(a.tau, b.tau)
        for arr in reachable_arrays(a):
            if arr.flags.writeable:
                arr[...] = np.nan
                scribbled += 1
            else:
                with pytest.raises(ValueError):
                    arr[...] = np.nan
    assert scribbled > 0  # the Pinocchio terms are the step's own copies, left writeable
    final = touched.step(*args)
    assert np.array_equal(final.tau, clean.step(*args).tau)


def test_results_share_no_memory_with_the_controller(panda) -> None:
    from vffnull.bench.command import load_bench_run

    c = load_bench_run("panda").controller
    s = capture_states("panda")[100]
    step = c.step(s.q, s.v, s.x_r, s.dx_r, s.ddx_r, s.positions, None, s.t)
    basis = c._basis
    assert basis is not None
    private = [basis.previous, basis.staged]
    private += [v for v in vars(c).values() if isinstance(v, np.ndarray)]
    for arr in [*reachable_arrays(step), c.basis.previous, c.basis.staged]:  # type: ignore[union-attr]
        for mine in private:
            assert not np.shares_memory(arr, mine)


def test_the_basis_a_caller_reads_is_a_copy(case1) -> None:
    """Writing into ``controller.basis`` (its arrays, or committing it) changes nothing."""
    touched, clean = case1.controller, vffnull.build_run(case1.scenario).controller
    q, v = case1.q0, np.zeros(4)
    args = (q, v, np.array([3.0, 1.0]), np.zeros(2), np.zeros(2), np.array([[1.8, 2.1, 0.0]]))
    touched.reset()
    for c in (touched, clean):
        c.step(*args)
    basis = touched.basis
    assert basis is not None
    assert np.array_equal(basis.J_N, clean.basis.J_N)  # type: ignore[union-attr]
    basis.previous[...] = np.nan
    basis.staged[...] = np.nan
    basis.commit()
    assert np.array_equal(touched.step(*args).tau, clean.step(*args).tau)


@pytest.fixture(scope="module")
def case1():
    return vffnull.build_run(vffnull.load_scenario(ROOT / "scenarios" / "paper_case1.toml"))


def test_step_names_bad_references(case1) -> None:
    c, q, v = case1.controller, case1.q0, np.zeros(4)
    ok = (np.array([3.0, 1.0]), np.zeros(2), np.zeros(2))
    obstacles = np.zeros((1, 3))
    with pytest.raises(StateError, match=r"x_r: expected 2 entries .*got shape \(3,\)"):
        c.step(q, v, np.zeros(3), *ok[1:], obstacles)
    with pytest.raises(StateError, match=r"dx_r: non-finite entries at indices \[1\]"):
        c.step(q, v, ok[0], np.array([0.0, np.nan]), ok[2], obstacles)
    with pytest.raises(StateError, match=r"ddx_r: .*task axis 'xy'"):
        c.step(q, v, *ok[:2], [[0.0, 0.0]], obstacles)
    with pytest.raises(StateError, match=r"f_hat"):
        c.step(q, v, *ok, obstacles, f_hat=np.zeros(5))
    # lists are fine
    step = c.step(q, v, [3.0, 1.0], [0.0, 0.0], [0.0, 0.0], [[1.8, 2.1, 0.0]])
    assert np.all(np.isfinite(step.tau))


def test_step_names_bad_obstacle_arrays(case1) -> None:
    c, q, v = case1.controller, case1.q0, np.zeros(4)
    ref = (np.array([3.0, 1.0]), np.zeros(2), np.zeros(2))
    for bad, found in ((np.zeros((0, 3)), r"\(0, 3\)"), (np.zeros(3), r"\(3,\)")):
        with pytest.raises(StateError, match=rf"obstacle_positions.*{found}.*\(1, 3\)"):
            c.step(q, v, *ref, bad)
    with pytest.raises(StateError, match="obstacle_positions"):
        c.step(q, v, *ref, np.array([[np.nan, 0.0, 0.0]]))


@pytest.mark.parametrize(
    ("argument", "value", "found"),
    [
        ("x_r", ["3.2", "1.8"], "strings"),
        ("x_r", [True, True], "booleans"),
        ("dx_r", [1j, 0.0], "complex numbers"),
        ("ddx_r", np.ma.masked_array([0.0, 0.0], [0, 1]), "a masked array"),
        ("f_hat", np.array(["0", "0"]), "strings"),
        ("q", np.ma.masked_array([0.7, 0.0, -1.5, 0.0], [0, 1, 0, 0]), "a masked array"),
        ("v", np.zeros(4, dtype=bool), "booleans"),
        ("obstacle_positions", [["1.8", "2.1", "0"]], "strings"),
        ("obstacle_positions", np.array([[True, False, True]]), "booleans"),
        ("obstacle_positions", np.array([[1j, 0, 0]]), "complex numbers"),
        ("obstacle_positions", np.ma.masked_array(np.zeros((1, 3)), [[0, 1, 0]]), "masked"),
    ],
)
def test_step_refuses_what_is_not_real_numbers(case1, argument: str, value, found: str) -> None:
    """Of the right shape, but not real numbers (or a mask that numpy would drop): refused,
    naming the argument, never read as numbers."""
    args = {
        "q": case1.q0,
        "v": np.zeros(4),
        "x_r": np.array([3.2, 1.8]),
        "dx_r": np.zeros(2),
        "ddx_r": np.zeros(2),
        "obstacle_positions": np.array([[1.8, 2.1, 0.0]]),
        "f_hat": None,
    }
    args[argument] = value
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # (not a ComplexWarning either)
        with pytest.raises(StateError, match=rf"{argument}.*{found}"):
            case1.controller.step(**args)


def test_a_term_of_the_wrong_shape_is_named(case1) -> None:
    class Bad:
        name = "bad"

        def torque(self, ctx):
            return np.zeros(3)

    c = case1.controller
    own = vffnull.Controller(c.robot, c.gains, c.q_rest, c.field, c.policy, extra_terms=[Bad()])
    with pytest.raises(StateError, match=r"null-space term 'bad'.*4 finite numbers.*\(3,\)"):
        own.step(case1.q0, np.zeros(4), [3.0, 1.0], [0.0, 0.0], [0.0, 0.0], [[1.8, 2.1, 0.0]])
