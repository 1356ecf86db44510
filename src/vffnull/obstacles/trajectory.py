"""Vector reference trajectories made of scalar expressions of time ``t``.

A scenario gives a reference such as
``position: ["0.5 - 0.04*t**3 + 0.06*t**2", 0.0, "2.1 - sin(t - 1)"]``;
:meth:`Trajectory.from_spec` compiles each entry with
:func:`~vffnull.expressions.compile_expression` (entry ``i`` is named ``f"{field}[{i}]"`` in error
messages) and :meth:`Trajectory.evaluate` returns the position with its exact velocity and
acceleration.

A trajectory knows the key path of each component (:attr:`Trajectory.paths`) and the scenario
file it came from (:attr:`Trajectory.source`), so that an expression that fails during a run
raises an :class:`~vffnull.expressions.EvaluationError` (an
:class:`~vffnull.errors.ExpressionError`) naming both, the time and what failed:
``"scenarios/x.toml: obstacles[0].position[1]: expression '1/(t - 0.1)' cannot be evaluated at
t = 0.1 s: division by zero"``. :meth:`Trajectory.check_times` samples it before a run.

:meth:`Trajectory.from_callable` builds one from Python functions of time instead
(:class:`CallableTrajectory`, see :mod:`vffnull.obstacles.functions`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from vffnull.errors import ScenarioError
from vffnull.expressions import EvaluationError, Expression, compile_expression
from vffnull.obstacles.functions import TimeFunctions

__all__ = [
    "CallableTrajectory",
    "Trajectory",
    "TrajectoryPoint",
    "beyond_bound",
]


class TrajectoryPoint(NamedTuple):
    """A trajectory sample: position with its first and second time derivatives.

    Attributes:
        position: Position, shape ``(dim,)`` [unit].
        velocity: First time derivative, shape ``(dim,)`` [unit/s].
        acceleration: Second time derivative, shape ``(dim,)`` [unit/s^2].
    """

    position: NDArray[np.float64]
    velocity: NDArray[np.float64]
    acceleration: NDArray[np.float64]


class Trajectory:
    """A vector of scalar expressions of time, evaluated together.

    Attributes:
        expressions: The compiled expressions, one per coordinate.
        field: The scenario field the trajectory came from.
        source: The scenario file it came from, or ``""``.
        paths: The key path of each coordinate (``obstacles[0].position[1]``).
        dim: The number of coordinates.
        is_constant: True if no coordinate depends on ``t``.
        texts: The source texts of the coordinates.
    """

    __slots__ = (
        "_base",
        "_dim",
        "_expressions",
        "_field",
        "_is_constant",
        "_source",
        "_varying",
    )

    def __init__(
        self, expressions: Iterable[Expression], field: str = "trajectory", source: str = ""
    ) -> None:
        """Build a trajectory from already compiled expressions.

        Args:
            expressions: One expression per coordinate (at least one); each expression's
                :attr:`~vffnull.expressions.Expression.field` is its key path.
            field: The scenario field, for error messages.
            source: The scenario file, named in error messages (``""``: none).

        Raises:
            ScenarioError: If there are no expressions or an entry is not an
                :class:`~vffnull.expressions.Expression`.
        """
        prefix = f"{source}: " if source else ""
        exprs = tuple(expressions)
        if not exprs:
            raise ScenarioError(f"{prefix}{field}: a trajectory needs at least one coordinate")
        for i, expr in enumerate(exprs):
            if not isinstance(expr, Expression):
                raise ScenarioError(
                    f"{prefix}{field}[{i}]: expected a compiled Expression, got "
                    f"{type(expr).__name__}"
                )
        self._expressions = exprs
        self._field = field
        self._source = source
        self._dim = len(exprs)
        self._is_constant = all(expr.is_constant for expr in exprs)
        # position_at: the constant coordinates' values (evaluated at the first call) and the
        # coordinates that depend on t
        self._base: NDArray[np.float64] | None = None
        self._varying = tuple((i, e) for i, e in enumerate(exprs) if not e.is_constant)

    @classmethod
    def from_spec(
        cls, spec: Sequence[str | float | int], field: str, source: str = ""
    ) -> Trajectory:
        """Compile a scenario list of expressions.

        Args:
            spec: One entry per coordinate, each an expression string in ``t`` or a number.
            field: The scenario field, e.g. ``reference.position``; entry ``i`` is reported as
                ``f"{field}[{i}]"``.
            source: The scenario file, named in every error message (``""``: none).

        Returns:
            The compiled trajectory.

        Raises:
            ScenarioError: If ``spec`` is not a non-empty list.
            ExpressionError: If an entry is not an allowed expression (a subclass of
                :class:`~vffnull.errors.ScenarioError`).
        """
        prefix = f"{source}: " if source else ""
        if isinstance(spec, str | bytes | Mapping) or not isinstance(spec, Iterable):
            raise ScenarioError(
                f"{prefix}{field}: expected a list of expressions of t or numbers, got "
                f"{type(spec).__name__}"
            )
        entries = list(spec)
        if not entries:
            raise ScenarioError(
                f"{prefix}{field}: expected a non-empty list of expressions, got []"
            )
        try:
            exprs = [compile_expression(entry, f"{field}[{i}]") for i, entry in enumerate(entries)]
        except EvaluationError as exc:
            raise exc.with_source(source) from None
        except ScenarioError as exc:  # ExpressionError included: keep the class
            if not source:
                raise
            raise type(exc)(f"{prefix}{exc}") from None
        return cls(exprs, field, source)

    @classmethod
    def constant(cls, values: ArrayLike, field: str = "constant") -> Trajectory:
        """Build a trajectory that stays at ``values``.

        Args:
            values: The constant position, a 1-D array-like of finite numbers.
            field: The scenario field, for error messages.

        Returns:
            A constant trajectory with zero velocity and acceleration.

        Raises:
            ScenarioError: If ``values`` is not a non-empty 1-D array of numbers.
            ExpressionError: If a value is not finite.
        """
        try:
            array = np.asarray(values, dtype=float)
        except (TypeError, ValueError) as exc:
            raise ScenarioError(f"{field}: expected a list of numbers ({exc})") from None
        if array.ndim == 0:
            array = array.reshape(1)
        if array.ndim != 1:
            raise ScenarioError(f"{field}: expected a 1-D list of numbers, got shape {array.shape}")
        return cls.from_spec([float(v) for v in array], field)

    @classmethod
    def from_callable(
        cls,
        position: Callable[[float], ArrayLike],
        velocity: Callable[[float], ArrayLike] | None = None,
        acceleration: Callable[[float], ArrayLike] | None = None,
        *,
        dim: int,
        name: str = "trajectory",
    ) -> Trajectory:
        """Build a trajectory from Python functions of time, for scripted runs (see
        :mod:`vffnull.obstacles.functions`).

        Args:
            position: ``position(t)``: ``dim`` numbers [unit] at time ``t`` [s].
            velocity: Its time derivative [unit/s]; None: central differences (step 1e-4 s).
            acceleration: Its second derivative [unit/s^2]; None: central differences.
            dim: The number of coordinates.
            name: The trajectory's name in error messages (``reference``, an obstacle's name).

        Raises:
            ScenarioError: A function that is not callable, or ``dim`` not >= 1.
        """
        return CallableTrajectory(TimeFunctions(position, velocity, acceleration, dim, name))

    @property
    def expressions(self) -> tuple[Expression, ...]:
        """The compiled expressions, one per coordinate."""
        return self._expressions

    @property
    def field(self) -> str:
        """The scenario field the trajectory came from."""
        return self._field

    @property
    def source(self) -> str:
        """The scenario file the trajectory came from, or ``""``."""
        return self._source

    @property
    def paths(self) -> tuple[str, ...]:
        """The key path of each coordinate, e.g. ``("reference.position[0]", ...)``."""
        return tuple(expr.field for expr in self._expressions)

    @property
    def dim(self) -> int:
        """The number of coordinates."""
        return self._dim

    @property
    def is_constant(self) -> bool:
        """True if no coordinate depends on ``t``."""
        return self._is_constant

    @property
    def texts(self) -> tuple[str, ...]:
        """The source text of each coordinate, e.g. for writing run summaries."""
        return tuple(expr.text for expr in self._expressions)

    def evaluate(self, t: float) -> TrajectoryPoint:
        """Evaluate position, velocity and acceleration at ``t``.

        Args:
            t: Time [s].

        Returns:
            A :class:`TrajectoryPoint` of three fresh arrays of shape ``(dim,)``.

        Raises:
            EvaluationError: If a coordinate or a derivative is undefined or not finite at
                ``t``; the message names :attr:`source`, the key path and ``t`` (an
                :class:`~vffnull.errors.ExpressionError`).
        """
        try:
            jets = [expr.derivatives(t) for expr in self._expressions]
        except EvaluationError as exc:
            raise exc.with_source(self._source) from None
        table = np.array(jets, dtype=float).reshape(self._dim, 3)
        return TrajectoryPoint(table[:, 0].copy(), table[:, 1].copy(), table[:, 2].copy())

    def position_at(self, t: float) -> NDArray[np.float64]:
        """Evaluate only the position at ``t``.

        Args:
            t: Time [s].

        Returns:
            A fresh array of shape ``(dim,)``.

        Raises:
            EvaluationError: As :meth:`evaluate`, for the values only.
        """
        base = self._base
        if base is None:
            base = np.array([0.0 if not e.is_constant else e.value(0.0) for e in self._expressions])
            self._base = base
        out = base.copy()
        try:
            for i, expr in self._varying:
                out[i] = expr.value(t)
        except EvaluationError as exc:
            raise exc.with_source(self._source) from None
        return out

    def check_times(
        self, times: Iterable[float], *, derivatives: bool = False, bound: float = math.inf
    ) -> None:
        """Evaluate every coordinate that depends on ``t`` at each of ``times``, in order.

        Used before a run, to refuse a formula that fails during it (``1/(t - 0.1)``,
        ``log(t - 5)``, ``sqrt(1 - t)``) or leaves the range the run can use before the first
        step.

        Args:
            times: The times [s].
            derivatives: Check the first and second derivatives too (as :meth:`evaluate`
                needs), not only the values (as :meth:`position_at` needs).
            bound: The largest magnitude a value may reach (its unit's: [m] for a path).

        Raises:
            EvaluationError: At the first time where a coordinate fails or goes beyond
                ``bound``, naming :attr:`source`, its key path, the time and what failed.
        """
        if not self._varying:
            return
        exprs = [expr for _, expr in self._varying]
        try:
            for t in times:
                for expr in exprs:
                    x = expr.derivatives(t).value if derivatives else expr.value(t)
                    if not abs(x) <= bound:
                        raise beyond_bound(expr, t, x, bound)
        except EvaluationError as exc:
            raise exc.with_source(self._source) from None

    def __len__(self) -> int:
        return self._dim

    def __repr__(self) -> str:
        return f"Trajectory({list(self.texts)!r}, field={self._field!r})"

    def __reduce__(self) -> tuple[type[Trajectory], tuple[tuple[Expression, ...], str, str]]:
        return (Trajectory, (self._expressions, self._field, self._source))


class CallableTrajectory(Trajectory):
    """A trajectory of Python functions of time, from :meth:`Trajectory.from_callable`.

    It has no expressions and is never constant; its :attr:`texts` are ``f(t)[i]``, and it is
    checked at the first of the times only (see :mod:`vffnull.obstacles.functions`).

    Attributes:
        functions: The functions, called and checked (a
            :class:`~vffnull.obstacles.functions.TimeFunctions`).
    """

    __slots__ = ("functions",)

    def __init__(self, functions: TimeFunctions) -> None:
        self.functions = functions
        self._expressions, self._field, self._source = (), functions.name, ""
        self._dim, self._is_constant, self._base, self._varying = functions.dim, False, None, ()

    @property
    def paths(self) -> tuple[str, ...]:
        return tuple(f"{self._field}[{i}]" for i in range(self._dim))

    @property
    def texts(self) -> tuple[str, ...]:
        return self.functions.texts

    def evaluate(self, t: float) -> TrajectoryPoint:
        return TrajectoryPoint(*self.functions.evaluate(t))

    def position_at(self, t: float) -> NDArray[np.float64]:
        return self.functions.position(t)

    def check_times(
        self, times: Iterable[float], *, derivatives: bool = False, bound: float = math.inf
    ) -> None:
        # (a Python function is checked at the first time only, and not bounded: see
        # vffnull.obstacles.functions; the run checks what it gives at each tick)
        self.functions.check_times(times, derivatives=derivatives)

    def __repr__(self) -> str:
        return f"Trajectory.from_callable({self.functions.names[0]}, dim={self._dim}, ...)"

    def __reduce__(self) -> tuple[type[CallableTrajectory], tuple[TimeFunctions]]:  # type: ignore[override]
        return (CallableTrajectory, (self.functions,))


def beyond_bound(expr: Expression, t: float, x: float, bound: float) -> EvaluationError:
    """The error of a coordinate ``expr`` whose value x at time t [s] is beyond ``bound``."""
    return EvaluationError(
        expr.field, expr.text, t, f"its value {x:.7g} is beyond ±{bound:g}, the range a run accepts"
    )
