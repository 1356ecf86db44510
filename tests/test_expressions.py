"""Tests of the safe expression parser, its exact derivatives, and vector trajectories."""

from __future__ import annotations

import ast
import builtins
import inspect
import math
import pickle
from typing import Any

import numpy as np
import pytest

import vffnull.expressions as expressions_module
import vffnull.obstacles.trajectory as trajectory_module
from vffnull.errors import ExpressionError, ScenarioError
from vffnull.expressions import EvaluationError, Expression, Jet, compile_expression
from vffnull.obstacles.trajectory import Trajectory, TrajectoryPoint

FIELD = "reference.position[1]"

# (expression, reference implementation, sample times away from kinks and singularities)
CASES: list[tuple[str, Any, list[float]]] = [
    (
        "0.5 - 0.04*t**3 + 0.06*t**2",
        lambda t: 0.5 - 0.04 * t**3 + 0.06 * t**2,
        [-1.3, 0.0, 0.7, 2.5],
    ),
    ("2.1 - sin(t - 1)", lambda t: 2.1 - math.sin(t - 1), [-0.4, 0.0, 1.0, 3.3]),
    ("exp(-t)*cos(2*pi*t)", lambda t: math.exp(-t) * math.cos(2 * math.pi * t), [0.0, 0.3, 1.7]),
    ("sqrt(1+t**2)", lambda t: math.sqrt(1 + t**2), [-2.0, 0.0, 0.5, 3.0]),
    ("log(2+t)", lambda t: math.log(2 + t), [-1.5, 0.0, 4.0]),
    ("tan(t/3)", lambda t: math.tan(t / 3), [-2.0, 0.0, 1.0, 3.5]),
    ("t**t", lambda t: t**t, [0.3, 1.0, 2.2]),
    ("abs(sin(t))", lambda t: abs(math.sin(t)), [0.5, 2.0, 4.0, -1.0]),
    ("max(t, 1)", lambda t: max(t, 1.0), [0.2, 1.5, 3.0]),
    ("min(sin(t), cos(t))", lambda t: min(math.sin(t), math.cos(t)), [0.2, 1.5, 3.0, 5.0]),
    ("1/(1+t)", lambda t: 1 / (1 + t), [-0.5, 0.0, 2.0]),
    ("-t", lambda t: -t, [-1.0, 0.0, 2.0]),
    ("e**t", lambda t: math.e**t, [-1.0, 0.0, 1.5]),
    ("t**(-2) + t**0.5", lambda t: t ** (-2) + t**0.5, [0.5, 1.0, 2.0]),
    ("(1 + t**2)**1.5", lambda t: (1 + t**2) ** 1.5, [-1.0, 0.0, 0.8]),
    ("2**sin(t)", lambda t: 2 ** math.sin(t), [0.0, 1.0, 2.5]),
    ("(2 + cos(t))**(t/2)", lambda t: (2 + math.cos(t)) ** (t / 2), [0.0, 1.0, 2.0]),
    ("sin(t)/(2 + cos(3*t))", lambda t: math.sin(t) / (2 + math.cos(3 * t)), [0.0, 0.4, 2.0]),
    ("max(t**2, 2*t, 1 - t)", lambda t: max(t**2, 2 * t, 1 - t), [-1.0, 0.6, 3.0]),
    ("+(t*exp(t))*-2", lambda t: -2 * t * math.exp(t), [-0.5, 0.0, 1.0]),
    ("cos(t)**3", lambda t: math.cos(t) ** 3, [0.0, 0.5, 2.0]),
    ("(-t)**3", lambda t: (-t) ** 3, [-1.0, 0.5, 2.0]),
]

H1 = 1e-5
H2 = 1e-4


def _case_params() -> list[Any]:
    return [
        pytest.param(text, ref, t, id=f"{text}@{t}") for text, ref, times in CASES for t in times
    ]


@pytest.mark.parametrize(("text", "ref", "t"), _case_params())
def test_value_matches_reference(text: str, ref: Any, t: float) -> None:
    expr = compile_expression(text, FIELD)
    assert expr.value(t) == pytest.approx(ref(t), rel=1e-12, abs=1e-12)
    assert expr.derivatives(t).value == pytest.approx(ref(t), rel=1e-12, abs=1e-12)


@pytest.mark.parametrize(("text", "ref", "t"), _case_params())
def test_derivatives_match_central_differences(text: str, ref: Any, t: float) -> None:
    expr = compile_expression(text, FIELD)
    jet = expr.derivatives(t)
    first_fd = (ref(t + H1) - ref(t - H1)) / (2 * H1)
    second_fd = (ref(t + H2) - 2 * ref(t) + ref(t - H2)) / (H2 * H2)
    scale1 = max(1.0, abs(first_fd))
    scale2 = max(1.0, abs(second_fd))
    assert abs(jet.first - first_fd) <= 1e-7 * scale1, (jet.first, first_fd)
    assert abs(jet.second - second_fd) <= 1e-4 * scale2, (jet.second, second_fd)


def test_finite_difference_check_is_sensitive() -> None:
    """A wrong derivative (e.g. d/dt sin(2t) = cos(2t)) would fail the tolerances used above."""
    t = 0.7
    wrong = math.cos(2 * t)
    fd = (math.sin(2 * (t + H1)) - math.sin(2 * (t - H1))) / (2 * H1)
    assert abs(wrong - fd) > 1e-7 * max(1.0, abs(fd))
    assert compile_expression("sin(2*t)", FIELD).derivatives(t).first == pytest.approx(fd, rel=1e-8)


@pytest.mark.parametrize("t", [-2.0, -0.5, 0.0, 1.0, 3.0])
def test_cubic_closed_form(t: float) -> None:
    jet = compile_expression("t**3", FIELD).derivatives(t)
    assert jet == Jet(t**3, 3 * t**2, 6 * t)


def test_closed_forms() -> None:
    t = 1.3
    assert compile_expression("5*t**2 - 3*t + 2", FIELD).derivatives(t) == pytest.approx(
        (5 * t**2 - 3 * t + 2, 10 * t - 3, 10.0), rel=1e-15
    )
    assert compile_expression("sin(t)", FIELD).derivatives(t) == (
        math.sin(t),
        math.cos(t),
        -math.sin(t),
    )
    assert compile_expression("exp(2*t)", FIELD).derivatives(t) == pytest.approx(
        (math.exp(2 * t), 2 * math.exp(2 * t), 4 * math.exp(2 * t)), rel=1e-15
    )
    assert compile_expression("log(t)", FIELD).derivatives(t) == pytest.approx(
        (math.log(t), 1 / t, -1 / t**2), rel=1e-15
    )
    assert compile_expression("t", FIELD).derivatives(t) == (t, 1.0, 0.0)
    assert compile_expression("-t", FIELD).derivatives(t) == (-t, -1.0, -0.0)


def test_polynomial_from_scenario() -> None:
    expr = compile_expression("0.5 - 0.04*t**3 + 0.06*t**2", "reference.position[0]")
    for t in (0.0, 0.5, 1.0, 2.0):
        jet = expr.derivatives(t)
        assert jet.value == pytest.approx(0.5 - 0.04 * t**3 + 0.06 * t**2, rel=1e-14)
        assert jet.first == pytest.approx(-0.12 * t**2 + 0.12 * t, abs=1e-15)
        assert jet.second == pytest.approx(-0.24 * t + 0.12, abs=1e-15)


def test_active_branch_at_ties() -> None:
    # At a tie the branch active just after t is used.
    assert compile_expression("abs(t)", FIELD).derivatives(0.0) == (0.0, 1.0, 0.0)
    assert compile_expression("abs(-t)", FIELD).derivatives(0.0)[1:] == (1.0, 0.0)
    assert compile_expression("max(t, 1)", FIELD).derivatives(1.0) == (1.0, 1.0, 0.0)
    assert compile_expression("min(t, 1)", FIELD).derivatives(1.0) == (1.0, 0.0, 0.0)
    assert compile_expression("max(t, 1)", FIELD).derivatives(0.5) == (1.0, 0.0, 0.0)
    assert compile_expression("min(t, 1)", FIELD).derivatives(0.5) == (0.5, 1.0, 0.0)


def test_powers_at_zero() -> None:
    assert compile_expression("t**2", FIELD).derivatives(0.0) == (0.0, 0.0, 2.0)
    assert compile_expression("t**3", FIELD).derivatives(0.0) == (0.0, 0.0, 0.0)
    assert compile_expression("t**2.5", FIELD).derivatives(0.0) == (0.0, 0.0, 0.0)
    assert compile_expression("t**0", FIELD).derivatives(0.0) == (1.0, 0.0, 0.0)
    assert compile_expression("sqrt(t)", FIELD).value(0.0) == 0.0
    with pytest.raises(ExpressionError, match="unbounded"):
        compile_expression("sqrt(t)", FIELD).derivatives(0.0)
    with pytest.raises(ExpressionError, match="unbounded"):
        compile_expression("t**1.5", FIELD).derivatives(0.0)


@pytest.mark.parametrize(
    ("source", "value"),
    [
        (1.25, 1.25),
        (3, 3.0),
        (-2, -2.0),
        (np.float64(0.1), 0.1),
        ("2*pi", 2 * math.pi),
        ("e", math.e),
        ("  -1.5  ", -1.5),
        ("sqrt(2) + log(3)", math.sqrt(2) + math.log(3)),
        ("min(1, 2, -3)", -3.0),
        ("10**-3", 1e-3),
    ],
)
def test_constants(source: Any, value: float) -> None:
    expr = compile_expression(source, FIELD)
    assert expr.is_constant
    assert expr.value(12.0) == pytest.approx(value, rel=1e-15)
    assert expr.derivatives(-3.0) == (pytest.approx(value, rel=1e-15), 0.0, 0.0)


def test_number_text_round_trips() -> None:
    for number in (0.1, 1e-20, 123456.789, -7, 2.5e17):
        expr = compile_expression(number, FIELD)
        assert expr.value(0.0) == float(number)
    assert compile_expression(3, FIELD).text == "3"
    assert compile_expression(0.5, FIELD).text == "0.5"


def test_attributes_and_identity() -> None:
    expr = compile_expression("  2.1 - sin(t - 1) ", "reference.position[2]")
    assert expr.text == "2.1 - sin(t - 1)"
    assert expr.field == "reference.position[2]"
    assert not expr.is_constant
    assert isinstance(expr, Expression)
    assert expr == Expression("2.1 - sin(t - 1)", "reference.position[2]")
    assert hash(expr) == hash(Expression("2.1 - sin(t - 1)", "reference.position[2]"))
    with pytest.raises(AttributeError):
        expr._text = "t"
    clone = pickle.loads(pickle.dumps(expr))
    assert clone == expr
    assert clone.derivatives(0.3) == expr.derivatives(0.3)
    assert isinstance(expr.derivatives(0.3), Jet)
    assert isinstance(expr.value(np.float64(0.3)), float)


REFUSED = [
    ("__import__('os')", "'__import__'"),
    ("__import__('os').system('true')", "attribute"),
    ("t.real", "attribute"),
    ("x + 1", "'x'"),
    ("open('f')", "'open'"),
    ("[1][0]", "subscript"),
    ("lambda: 1", "lambda"),
    ("sin(t, 2)", "exactly 1 argument"),
    ("max(t)", "at least 2 arguments"),
    ("sin()", "exactly 1 argument"),
    ("'a'", "string"),
    ("b'a'", "bytes"),
    ("1 if t else 2", "conditional"),
    ("t > 1", "comparison"),
    ("t and 1", "boolean"),
    ("sin(x=t)", "keyword"),
    ("sin(**{})", "'**...'"),
    ("sin(*[t])", "starred"),
    ("f'{t}'", "f-string"),
    ("(y := t)", ":="),
    ("[t for t in (1, 2)]", "comprehension"),
    ("t // 2", "'//'"),
    ("t % 2", "'%'"),
    ("~t", "'~'"),
    ("not t", "'not'"),
    ("t, 1", "tuple"),
    ("{1: t}", "dict"),
    ("True", "boolean"),
    ("None", "None"),
    ("1j", "complex"),
    ("1e999", "non-finite"),
    ("inf", "'inf'"),
    ("nan", "'nan'"),
    ("sin", "without a call"),
    ("t(1)", "'t'"),
    ("sin(t)(1)", "not a function name"),
    ("math.sin(t)", "attribute"),
    ("().__class__", "attribute"),
    ("globals()", "'globals'"),
    ("...", "ellipsis"),
]


@pytest.mark.parametrize(("text", "found"), REFUSED, ids=[text for text, _ in REFUSED])
def test_refusals(text: str, found: str) -> None:
    with pytest.raises(ExpressionError) as info:
        compile_expression(text, FIELD)
    message = str(info.value)
    assert FIELD in message
    assert repr(text) in message
    assert found in message
    assert "allowed are" in message
    assert "sin, cos, tan, exp, log, sqrt, abs" in message
    assert isinstance(info.value, ScenarioError)


@pytest.mark.parametrize("text", ["1 +", "(t", "t t", "", "   ", "sin(t", "1 +* 2", "t\0"])
def test_syntax_errors(text: str) -> None:
    with pytest.raises(ExpressionError) as info:
        compile_expression(text, "reference.position[0]")
    assert "reference.position[0]" in str(info.value)


@pytest.mark.parametrize("source", [None, True, [1.0], {"a": 1}, b"t", float("nan"), math.inf])
def test_bad_source_types(source: Any) -> None:
    with pytest.raises(ExpressionError, match=r"reference\.position\[1\]"):
        compile_expression(source, FIELD)


def test_limits() -> None:
    with pytest.raises(ExpressionError, match="too long"):
        compile_expression("+".join(["t"] * 2000), FIELD)
    with pytest.raises(ExpressionError, match="nesting"):
        compile_expression("-" * 300 + "t", FIELD)
    with pytest.raises(ExpressionError, match="overflow"):
        compile_expression("9**9**9**9", FIELD)
    # A long polynomial is fine.
    poly = compile_expression(" + ".join(f"{k}*t**{k}" for k in range(60)), FIELD)
    assert poly.value(1.0) == pytest.approx(sum(range(60)))


@pytest.mark.parametrize(
    ("text", "reason"),
    [
        ("log(-1)", "log"),
        ("sqrt(-2)", "sqrt"),
        ("1/(2-2)", "division"),
        ("(-8)**(1/3)", "negative"),
    ],
)
def test_constant_domain_errors_at_compile_time(text: str, reason: str) -> None:
    with pytest.raises(ExpressionError, match=reason) as info:
        compile_expression(text, FIELD)
    assert FIELD in str(info.value)


@pytest.mark.parametrize(
    ("text", "t", "reason"),
    [
        ("log(t)", -1.0, "log"),
        ("log(t)", 0.0, "log"),
        ("sqrt(t - 1)", 0.5, "sqrt"),
        ("1/(1 - t)", 1.0, "division by zero"),
        ("t**(-1)", 0.0, "zero raised"),
        ("t**0.5", -1.0, "negative base"),
        ("t**t", -1.0, "positive base"),
        ("exp(t)", 1000.0, "overflow"),
        ("exp(t)*exp(t)", 400.0, "not finite"),
        ("sin(exp(t)*exp(t))", 400.0, "domain"),
    ],
)
def test_domain_errors_at_evaluation(text: str, t: float, reason: str) -> None:
    expr = compile_expression(text, "reference.orientation[0]")
    for method in (expr.value, expr.derivatives):
        with pytest.raises(ExpressionError, match=reason) as info:
            method(t)
        message = str(info.value)
        assert "reference.orientation[0]" in message
        assert repr(text) in message
        assert f"t = {t!r}" in message


def test_never_uses_eval_or_exec(monkeypatch: pytest.MonkeyPatch) -> None:
    real_compile = builtins.compile

    def forbidden(*args: Any, **kwargs: Any) -> Any:
        raise AssertionError("eval/exec must not be called")

    def ast_only_compile(source: Any, filename: Any, mode: str, flags: int = 0, *a: Any, **k: Any):
        if not flags & ast.PyCF_ONLY_AST:
            raise AssertionError("compile to code must not be called")
        return real_compile(source, filename, mode, flags, *a, **k)

    monkeypatch.setattr(builtins, "eval", forbidden)
    monkeypatch.setattr(builtins, "exec", forbidden)
    monkeypatch.setattr(builtins, "compile", ast_only_compile)
    expr = compile_expression("exp(-t)*cos(2*pi*t) + max(t, 1)**2 + t**t", FIELD)
    jet = expr.derivatives(0.5)
    assert all(math.isfinite(x) for x in jet)
    assert expr.value(0.5) == jet.value
    spec: list[str | float | int] = ["sin(t)", 1, "t**2"]
    traj = Trajectory.from_spec(spec, "reference.position")
    assert traj.evaluate(0.5).position.shape == (3,)
    with pytest.raises(ExpressionError):
        compile_expression("__import__('os').system('echo hacked')", FIELD)


@pytest.mark.parametrize("module", [expressions_module, trajectory_module])
def test_source_has_no_dynamic_code(module: Any) -> None:
    tree = ast.parse(inspect.getsource(module))
    names = {node.id for node in ast.walk(tree) if isinstance(node, ast.Name)}
    attrs = {node.attr for node in ast.walk(tree) if isinstance(node, ast.Attribute)}
    assert not ({"eval", "exec", "compile", "__import__"} & (names | attrs))


# --------------------------------------------------------------------------------------------------
# Trajectory
# --------------------------------------------------------------------------------------------------


def test_trajectory_from_spec() -> None:
    spec: list[str | float | int] = ["0.5 - 0.04*t**3 + 0.06*t**2", 0.0, "2.1 - sin(t - 1)"]
    traj = Trajectory.from_spec(spec, "reference.position")
    assert traj.dim == 3
    assert len(traj) == 3
    assert not traj.is_constant
    assert traj.texts == ("0.5 - 0.04*t**3 + 0.06*t**2", "0", "2.1 - sin(t - 1)")
    assert [e.field for e in traj.expressions] == [
        "reference.position[0]",
        "reference.position[1]",
        "reference.position[2]",
    ]
    t = 1.0
    point = traj.evaluate(t)
    assert isinstance(point, TrajectoryPoint)
    for array in point:
        assert isinstance(array, np.ndarray)
        assert array.shape == (3,)
        assert array.dtype == np.float64
    np.testing.assert_allclose(point.position, [0.52, 0.0, 2.1], rtol=1e-14)
    np.testing.assert_allclose(point.velocity, [0.0, 0.0, -1.0], atol=1e-15)
    np.testing.assert_allclose(point.acceleration, [-0.12, 0.0, 0.0], atol=1e-15)
    np.testing.assert_array_equal(traj.position_at(t), point.position)
    for tt in (0.0, 0.5, 2.0):  # constant coordinates are cached, the others evaluated
        np.testing.assert_array_equal(traj.position_at(tt), traj.evaluate(tt).position)
    traj.position_at(t)[:] = 99.0
    np.testing.assert_array_equal(traj.position_at(t), point.position)
    # Returned arrays are fresh: mutating one does not affect the next evaluation.
    point.position[:] = 99.0
    np.testing.assert_allclose(traj.evaluate(t).position, [0.52, 0.0, 2.1], rtol=1e-14)


def test_trajectory_field_names_in_errors() -> None:
    with pytest.raises(ExpressionError, match=r"reference\.position\[2\]"):
        Trajectory.from_spec(["t", "1", "x"], "reference.position")
    traj = Trajectory.from_spec(["t", "log(t)"], "reference.position")
    with pytest.raises(ExpressionError, match=r"reference\.position\[1\]"):
        traj.evaluate(-1.0)
    with pytest.raises(ExpressionError, match=r"reference\.position\[1\]"):
        traj.position_at(-1.0)


@pytest.mark.parametrize("spec", ["t", [], {"x": "t"}, 3.0, None])
def test_trajectory_bad_spec(spec: Any) -> None:
    with pytest.raises(ScenarioError, match=r"reference\.position"):
        Trajectory.from_spec(spec, "reference.position")


def test_trajectory_constant() -> None:
    traj = Trajectory.constant([0.1, -0.2, 0.3, 1e-9])
    assert traj.dim == 4
    assert traj.is_constant
    point = traj.evaluate(5.0)
    np.testing.assert_array_equal(point.position, [0.1, -0.2, 0.3, 1e-9])
    np.testing.assert_array_equal(point.velocity, np.zeros(4))
    np.testing.assert_array_equal(point.acceleration, np.zeros(4))
    np.testing.assert_array_equal(
        Trajectory.constant(np.array([1.0, 2.0])).position_at(0.0), [1.0, 2.0]
    )
    with pytest.raises(ScenarioError):
        Trajectory.constant([[1.0, 2.0]])
    with pytest.raises(ScenarioError):
        Trajectory.constant([])
    with pytest.raises(ExpressionError):
        Trajectory.constant([1.0, math.nan])
    assert Trajectory.from_spec([1, "2*pi"], "q").is_constant


def test_trajectory_evaluation_matches_scalar_expressions() -> None:
    texts = ["exp(-t)*cos(2*pi*t)", "sqrt(1+t**2)", "abs(sin(t))"]
    traj = Trajectory.from_spec(texts, "ref")
    for t in (0.2, 1.1, 2.7):
        point = traj.evaluate(t)
        for i, text in enumerate(texts):
            jet = compile_expression(text, "x").derivatives(t)
            assert (point.position[i], point.velocity[i], point.acceleration[i]) == jet


# --------------------------------------------------------------------------------------------------
# Evaluation errors name the file, the key path and the time
# --------------------------------------------------------------------------------------------------


def test_evaluation_error_carries_what_failed() -> None:
    expr = compile_expression("1/(t - 0.1)", "obstacles[0].position[1]")
    with pytest.raises(EvaluationError) as info:
        expr.value(0.1)
    exc = info.value
    assert isinstance(exc, ExpressionError) and isinstance(exc, ScenarioError)
    assert (exc.field, exc.text, exc.t, exc.reason, exc.source) == (
        "obstacles[0].position[1]",
        "1/(t - 0.1)",
        0.1,
        "division by zero",
        "",
    )
    assert str(exc) == (
        "obstacles[0].position[1]: expression '1/(t - 0.1)' cannot be evaluated at t = 0.1 s: "
        "division by zero"
    )
    named = exc.with_source("scenarios/x.toml")
    assert str(named) == "scenarios/x.toml: " + str(exc) and named.source == "scenarios/x.toml"
    assert named.with_source("other.toml") is named
    clone = pickle.loads(pickle.dumps(named))
    assert type(clone) is EvaluationError and str(clone) == str(named) and clone.t == 0.1


def test_trajectory_names_its_source_and_paths_in_errors() -> None:
    traj = Trajectory.from_spec([0.5, "1/(t - 0.1)", "log(t)"], "obstacles[0].position", "s.toml")
    assert traj.source == "s.toml"
    assert traj.paths == (
        "obstacles[0].position[0]",
        "obstacles[0].position[1]",
        "obstacles[0].position[2]",
    )
    for call in (traj.position_at, traj.evaluate):
        with pytest.raises(EvaluationError) as info:
            call(0.1)
        assert str(info.value).startswith("s.toml: obstacles[0].position[1]: ")
        assert info.value.t == 0.1 and info.value.source == "s.toml"
    with pytest.raises(EvaluationError, match=r"^s\.toml: obstacles\[0\]\.position\[2\]: .*log"):
        traj.position_at(-1.0)
    # compile errors name the file too
    with pytest.raises(ExpressionError, match=r"^s\.toml: reference\.position\[1\]: "):
        Trajectory.from_spec(["t", "x"], "reference.position", "s.toml")
    with pytest.raises(ScenarioError, match=r"^s\.toml: reference\.position: "):
        Trajectory.from_spec([], "reference.position", "s.toml")
    # without a source, the messages are the expressions' own
    with pytest.raises(EvaluationError, match=r"^obstacles\[0\]\.position\[1\]: "):
        Trajectory.from_spec([0.5, "1/(t - 0.1)", 0], "obstacles[0].position").position_at(0.1)


def test_trajectory_check_times() -> None:
    traj = Trajectory.from_spec(["sqrt(abs(1 - t))", "log(abs(t - 2))"], "ref", "s.toml")
    traj.check_times([0.0, 0.5, 1.0, 1.5])  # values: all defined
    with pytest.raises(EvaluationError) as info:
        traj.check_times([0.0, 0.5, 1.0, 1.5], derivatives=True)
    assert info.value.t == 1.0 and info.value.field == "ref[0]" and "unbounded" in str(info.value)
    with pytest.raises(EvaluationError) as info:
        traj.check_times([0.0, 2.0, 3.0])
    assert info.value.t == 2.0 and info.value.field == "ref[1]"
    Trajectory.constant([1.0, 2.0]).check_times([0.0, 1e300])  # nothing depends on t


def test_trajectory_pickles_with_its_source() -> None:
    traj = Trajectory.from_spec(["sin(t)", 1.0], "reference.position", "s.toml")
    clone = pickle.loads(pickle.dumps(traj))
    assert clone.source == "s.toml" and clone.paths == traj.paths
    np.testing.assert_array_equal(clone.evaluate(0.3).position, traj.evaluate(0.3).position)


def test_a_refused_operator_is_found_where_it_is() -> None:
    """The column is the operator's own (it was its left operand's: column 1 for 't^2'), and
    '^' gets the hint to write '**'."""
    from vffnull.errors import ExpressionError
    from vffnull.obstacles.trajectory import Trajectory

    for text, found in [
        ("t^2", "the operator '^' (a power is written **) (column 2)"),
        ("0.3 - 0.1*t^2", "the operator '^' (a power is written **) (column 12)"),
        ("0.3 + t & 1", "the operator '&' (column 9)"),
    ]:
        with pytest.raises(ExpressionError) as info:
            Trajectory.from_spec([text], "x")
        assert found in str(info.value), str(info.value)
