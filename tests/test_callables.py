"""Python functions of time as a reference or an obstacle path (Trajectory.from_callable,
Scenario.with_reference, Scenario.with_obstacle_path).

- the functions given are used as they are; derivatives not given are central differences whose
  errors stay within the bounds of vffnull.obstacles.functions' docstring (analytic functions);
- a function that raises, returns the wrong shape, something that is not numbers or values that
  are not finite raises a CallableError (an ExpressionError) naming the trajectory, the
  function, its role and t, with the function's exception as its cause;
- runs: paper case 2's reference and paper case 1's obstacle path given as Python functions give
  the expression runs' trajectories (to 1e-13 with exact derivatives, bit for bit for a path);
  a function that fails mid-run ends the run "failed" with the log up to then, written out;
- the README's example runs.
"""

from __future__ import annotations

import math
import pickle
from pathlib import Path

import numpy as np
import pytest
from test_api import run_example

import vffnull
from vffnull.errors import ExpressionError, ScenarioError
from vffnull.obstacles import CallableError, CallableTrajectory, Trajectory
from vffnull.obstacles.functions import STEP

EPS = np.finfo(float).eps


def wave(t: float) -> list[float]:
    return [math.sin(3 * t), math.exp(0.5 * t), t**4]


def wave_velocity(t: float) -> list[float]:
    return [3 * math.cos(3 * t), 0.5 * math.exp(0.5 * t), 4 * t**3]


def wave_derivatives(t: float) -> tuple[np.ndarray, ...]:
    """x, x', x'', x''', x'''' of :func:`wave`, each (3,)."""
    s, c, e = math.sin(3 * t), math.cos(3 * t), math.exp(0.5 * t)
    return tuple(
        np.array(row)
        for row in (
            [s, e, t**4],
            [3 * c, e / 2, 4 * t**3],
            [-9 * s, e / 4, 12 * t**2],
            [-27 * c, e / 8, 24 * t],
            [81 * s, e / 16, 24.0],
        )
    )


TIMES = np.linspace(0.0, 10.0, 201)


def test_given_functions_are_used_as_they_are() -> None:
    def acceleration(t: float) -> list[float]:
        return [-9 * math.sin(3 * t), 0.25 * math.exp(0.5 * t), 12 * t**2]

    traj = Trajectory.from_callable(wave, wave_velocity, acceleration, dim=3, name="ref")
    assert isinstance(traj, CallableTrajectory) and not traj.is_constant
    assert traj.dim == len(traj) == 3 and traj.field == "ref" and traj.expressions == ()
    assert traj.paths == ("ref[0]", "ref[1]", "ref[2]")
    assert traj.texts == ("wave(t)[0]", "wave(t)[1]", "wave(t)[2]")
    for t in (0.0, 0.7, 9.9):
        point = traj.evaluate(t)
        assert point.position.tolist() == wave(t)
        assert point.velocity.tolist() == wave_velocity(t)
        assert point.acceleration.tolist() == acceleration(t)
        assert traj.position_at(t).tolist() == wave(t)
    point = traj.evaluate(1.0)
    point.position[0] = 99.0  # fresh arrays: nothing the caller does reaches the next call
    assert traj.evaluate(1.0).position[0] == wave(1.0)[0]


def test_central_differences_stay_within_the_documented_errors() -> None:
    from_position = Trajectory.from_callable(wave, dim=3)
    from_velocity = Trajectory.from_callable(wave, wave_velocity, dim=3)
    worst = [0.0, 0.0, 0.0]
    for t in TIMES:
        x, v, _, x3, x4 = (np.abs(d) for d in wave_derivatives(t))
        exact = wave_derivatives(t)
        point = from_position.evaluate(t)
        # the module docstring's bounds (1 % over: t**4's truncation error is the bound itself)
        delta, delta_v = EPS * (x + t * v), EPS * (v + t * np.abs(exact[2]))
        v_bound = 1.01 * (STEP**2 / 6 * x3 + delta / STEP)
        a_bound = 1.01 * (STEP**2 / 12 * x4 + 4 * delta / STEP**2)
        av_bound = 1.01 * (STEP**2 / 6 * x4 + delta_v / STEP)
        v_err = np.abs(point.velocity - exact[1])
        a_err = np.abs(point.acceleration - exact[2])
        av_err = np.abs(from_velocity.evaluate(t).acceleration - exact[2])
        assert np.all(v_err <= v_bound), (t, v_err, v_bound)
        assert np.all(a_err <= a_bound), (t, a_err, a_bound)
        assert np.all(av_err <= av_bound), (t, av_err, av_bound)
        assert from_velocity.evaluate(t).velocity.tolist() == wave_velocity(t)
        worst = [max(w, e[0]) for w, e in zip(worst, (v_err, a_err, av_err), strict=True)]
    # sin(3t): the velocity's truncation error reaches its bound, 1.7e-9 * 27; the rounding
    # error of the acceleration grows with t (delta = eps (|x| + 3 t |cos 3t|))
    assert 4.4e-8 < worst[0] < 4.6e-8
    assert 1e-7 < worst[1] < 4 * EPS * 31 / STEP**2 and worst[2] < 1.4e-7


def test_a_position_alone_costs_three_calls_a_tick() -> None:
    calls: list[float] = []

    def position(t: float) -> list[float]:
        calls.append(t)
        return [t, t]

    Trajectory.from_callable(position, dim=2).evaluate(0.0)
    assert calls == [0.0, STEP, -STEP]


def _raises(t: float) -> list[float]:
    if t >= 0.25:
        raise ValueError("boom")
    return [0.0, 0.0]


@pytest.mark.parametrize(
    ("function", "dim", "message"),
    [
        (_raises, 2, "ValueError: boom"),
        (lambda t: [1.0, 2.0, 3.0], 2, "it returned shape (3,), where 2 numbers are expected"),
        (lambda t: [[1.0, 2.0]], 2, "it returned shape (1, 2), where 2 numbers are expected"),
        (lambda t: [math.nan, 1.0], 2, "it returned values that are not finite: [nan, 1.0]"),
        (lambda t: "ab", 2, "it returned str, not numbers"),
        (lambda t: None, 2, "it returned shape (), where 2 numbers are expected"),
    ],
    ids=["raises", "shape", "nested", "nan", "text", "none"],
)
def test_a_bad_function_names_the_trajectory_the_function_and_t(
    function: object, dim: int, message: str
) -> None:
    traj = Trajectory.from_callable(function, dim=dim, name="reference")  # type: ignore[arg-type]
    name = function.__qualname__  # type: ignore[attr-defined]
    for call in (traj.evaluate, traj.position_at):
        with pytest.raises(CallableError) as info:
            call(0.25)
        assert str(info.value) == (
            f"reference: the Python function {name!r} (the position) cannot be evaluated at "
            f"t = 0.25 s: {message}"
        )
        assert isinstance(info.value, ExpressionError)
        assert (info.value.name, info.value.role, info.value.t) == ("reference", "position", 0.25)
    if function is _raises:
        assert isinstance(info.value.__cause__, ValueError)
    copy = pickle.loads(pickle.dumps(info.value))
    assert type(copy) is CallableError and str(copy) == str(info.value)


@pytest.mark.filterwarnings("ignore:overflow encountered:RuntimeWarning")
def test_a_failing_derivative_names_its_role() -> None:
    def velocity(t: float) -> list[float]:
        return [1.0]

    traj = Trajectory.from_callable(wave, velocity, dim=3, name="obstacles[0].position")
    with pytest.raises(
        CallableError,
        match=r"'test_a_failing_derivative_names_its_role.<locals>"
        r"\.velocity' \(the velocity\) cannot be evaluated at t = 1.0 s: it "
        r"returned shape \(1,\)",
    ):
        traj.evaluate(1.0)
    assert traj.position_at(1.0).tolist() == wave(1.0)  # the position alone does not call it

    def huge(t: float) -> list[float]:
        return [1e308 if t > 0 else -1e308]

    with pytest.raises(CallableError, match="the differences for the velocity overflow"):
        Trajectory.from_callable(huge, dim=1).evaluate(0.0)


def test_construction_refuses_what_is_not_a_function_or_a_dimension() -> None:
    with pytest.raises(
        ScenarioError, match=r"^ref: the position must be a function of t, got int$"
    ):
        Trajectory.from_callable(3, dim=1, name="ref")  # type: ignore[arg-type]
    with pytest.raises(
        ScenarioError, match=r"^ref: the velocity must be a function of t, got list$"
    ):
        Trajectory.from_callable(wave, [1.0], dim=3, name="ref")  # type: ignore[arg-type]
    for dim in (0, 2.0, True):
        with pytest.raises(ScenarioError, match="ref: dim must be a whole number >= 1"):
            Trajectory.from_callable(wave, dim=dim, name="ref")  # type: ignore[arg-type]


def test_one_coordinate_may_be_a_plain_number_and_it_pickles() -> None:
    traj = Trajectory.from_callable(math.cos, dim=1, name="x")
    point = traj.evaluate(0.0)
    assert point.position.tolist() == [1.0] and abs(point.velocity[0]) < 1e-12
    copy = pickle.loads(pickle.dumps(traj))
    assert isinstance(copy, CallableTrajectory) and copy.field == "x"
    assert copy.position_at(0.5).tolist() == [math.cos(0.5)]


def case2_reference(t: float) -> list[float]:
    return [2.5, 0.5 - 0.04 * t**3 + 0.06 * t**2]


def case2_velocity(t: float) -> list[float]:
    return [0.0, -0.12 * t**2 + 0.12 * t]


def case2_acceleration(t: float) -> list[float]:
    return [0.0, -0.24 * t + 0.12]


def _series(scenario: vffnull.Scenario) -> dict[str, np.ndarray]:
    out = vffnull.run_scenario(scenario)
    assert out.summary["status"] == "ok", out.summary["error"]
    return out.result.series


def test_a_callable_reference_runs_as_the_expression() -> None:
    scenario = vffnull.load_scenario("paper_case2").with_duration(1.0)
    exact = Trajectory.from_callable(
        case2_reference, case2_velocity, case2_acceleration, dim=2, name="reference"
    )
    base, same = _series(scenario), _series(scenario.with_reference(exact))
    assert np.array_equal(same["x_ref"], base["x_ref"])
    for key in ("x", "q", "v", "tau"):  # round-off: 2e-16 m, 6e-17 rad, 2e-13 of 340 N m
        scale = np.max(np.abs(base[key]))
        assert np.max(np.abs(same[key] - base[key])) <= 1e-15 * scale, key
    # a bare function: its derivatives are differences, the run differs by their error only
    # (measured: 3e-10 rad, 7e-8 N m)
    approx = _series(scenario.with_reference(case2_reference))
    assert np.array_equal(approx["x_ref"], base["x_ref"])
    assert 1e-12 < np.max(np.abs(approx["q"] - base["q"])) < 1e-8


def test_a_callable_obstacle_path_runs_as_the_expression() -> None:
    scenario = vffnull.load_scenario("paper_case1").with_duration(1.0)
    moved = scenario.with_obstacle_path("disk", lambda t: [1.8, 2.1 - math.sin(t - 1), 0.0])
    assert moved.obstacles[0].position.texts[0].endswith(".<locals>.<lambda>(t)[0]")
    base, same = _series(scenario), _series(moved)
    for key in ("obstacle_position", "q", "tau", "clearance"):
        assert np.array_equal(same[key], base[key]), key


def test_a_function_that_fails_mid_run_ends_it_failed_with_its_log(tmp_path: Path) -> None:
    def reference(t: float) -> list[float]:
        if t >= 0.5:
            raise RuntimeError("the planner gave up")
        return [3.2, 1.8]

    scenario = vffnull.load_scenario("paper_case1").with_duration(1.0).with_reference(reference)
    out = vffnull.run_scenario(scenario, tmp_path / "o", plots=False, replay=False)
    assert out.summary["status"] == "failed"
    assert out.summary["error"] == (
        "t = 0.5000 s: reference.position: the Python function "
        "'test_a_function_that_fails_mid_run_ends_it_failed_with_its_log.<locals>.reference' "
        "(the position) cannot be evaluated at t = 0.5 s: RuntimeError: the planner gave up"
    )
    t = out.result.series["t"]
    # logged every 10 ticks, and the last tick computed
    assert t[0] == 0.0 and abs(t[-2] - 0.49) < 1e-12 and abs(t[-1] - 0.499) < 1e-12
    assert len(t) == 51
    assert out.summary["steps"] == 500
    written = np.load(tmp_path / "o" / "timeseries.npz")
    assert np.array_equal(written["t"], t)

    def path(t: float) -> list[float]:
        return [1.8, 2.1, 0.0] if t < 0.3 else [1.8, math.inf, 0.0]

    moved = vffnull.load_scenario("paper_case1").with_duration(1.0).with_obstacle_path("disk", path)
    out = vffnull.run_scenario(moved)
    assert out.summary["status"] == "failed" and out.result.series["t"][-1] == pytest.approx(0.299)
    assert "obstacles[0].position: the Python function" in out.summary["error"]
    assert (
        "at t = 0.3 s: it returned values that are not finite: [1.8, inf, 0.0]"
        in (out.summary["error"])
    )


def test_the_scenario_refuses_a_wrong_path_before_the_run() -> None:
    scenario = vffnull.load_scenario("paper_case1")
    with pytest.raises(CallableError, match=r"at t = 0.0 s: it returned shape \(3,\), where 2"):
        scenario.with_reference(lambda t: [1.0, 2.0, 3.0])
    three = Trajectory.from_callable(lambda t: [1.0, 2.0, 3.0], dim=3, name="r")
    with pytest.raises(
        ScenarioError,
        match=r"^reference.position: expected 2 coordinates \(one per component of task 'xy'\), "
        r"got 3$",
    ):
        scenario.with_reference(three)
    with pytest.raises(ScenarioError, match=r"^reference.position: expected a Trajectory or a "):
        scenario.with_reference("3.2")  # type: ignore[arg-type]
    with pytest.raises(
        ScenarioError, match=r"^no obstacle named 'ball'; the scenario's obstacles: 'disk'$"
    ):
        scenario.with_obstacle_path("ball", lambda t: [0.0, 0.0, 0.0])
    with pytest.raises(ScenarioError, match=r"^obstacles\[0\].position: expected 3 coordinates"):
        scenario.with_obstacle_path("disk", Trajectory.from_spec([1.0, 2.0], "p"))
    # expressions are still sampled over the whole run
    with pytest.raises(ExpressionError, match="division by zero"):
        scenario.with_obstacle_path("disk", Trajectory.from_spec([1.0, "1/(t - 2)", 0.0], "p"))
    # the scenario keeps its new path through with_duration, and records it in raw
    moved = scenario.with_obstacle_path("disk", wave).with_duration(2.0)
    assert moved.obstacles[0].position.texts == ("wave(t)[0]", "wave(t)[1]", "wave(t)[2]")
    assert moved.raw["obstacles"][0]["position"] == ["wave(t)[0]", "wave(t)[1]", "wave(t)[2]"]
    assert scenario.raw["obstacles"][0]["position"] == [1.8, "2.1 - sin(t - 1)", 0.0]


def test_readme_callable_example() -> None:
    ns, printed = run_example("callable")
    out = ns["out"]
    summary = out.summary  # type: ignore[attr-defined]
    assert summary["status"] == "ok"
    assert printed.split() == ["ok", str(summary["min_clearance_m"])]
    series = out.result.series  # type: ignore[attr-defined]
    t = series["t"]
    assert np.allclose(series["x_ref"][:, 1], 0.5 - 0.04 * t**3 + 0.06 * t**2, rtol=0, atol=1e-15)
    assert np.allclose(series["obstacle_position"][:, 0, 0], 1.6 + 0.05 * np.sin(t), atol=1e-15)
