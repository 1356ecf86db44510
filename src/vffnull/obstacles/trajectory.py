"""Vector reference trajectories made of scalar expressions of time ``t``.

A scenario gives a reference such as
``position: ["0.5 - 0.04*t**3 + 0.06*t**2", 0.0, "2.1 - sin(t - 1)"]``;
:meth:`Trajectory.from_spec` compiles each entry with
:func:`~vffnull.expressions.compile_expression` (entry ``i`` is named ``f"{field}[{i}]"`` in error
messages) and :meth:`Trajectory.evaluate` returns the position with its exact velocity and
acceleration.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from vffnull.errors import ScenarioError
from vffnull.expressions import Expression, compile_expression

__all__ = ["Trajectory", "TrajectoryPoint"]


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
        dim: The number of coordinates.
        is_constant: True if no coordinate depends on ``t``.
        texts: The source texts of the coordinates.
    """

    __slots__ = ("_base", "_dim", "_expressions", "_field", "_is_constant", "_varying")

    def __init__(self, expressions: Iterable[Expression], field: str = "trajectory") -> None:
        """Build a trajectory from already compiled expressions.

        Args:
            expressions: One expression per coordinate (at least one).
            field: The scenario field, for error messages.

        Raises:
            ScenarioError: If there are no expressions or an entry is not an
                :class:`~vffnull.expressions.Expression`.
        """
        exprs = tuple(expressions)
        if not exprs:
            raise ScenarioError(f"{field}: a trajectory needs at least one coordinate")
        for i, expr in enumerate(exprs):
            if not isinstance(expr, Expression):
                raise ScenarioError(
                    f"{field}[{i}]: expected a compiled Expression, got {type(expr).__name__}"
                )
        self._expressions = exprs
        self._field = field
        self._dim = len(exprs)
        self._is_constant = all(expr.is_constant for expr in exprs)
        # position_at: the constant coordinates' values (evaluated at the first call) and the
        # coordinates that depend on t
        self._base: NDArray[np.float64] | None = None
        self._varying = tuple((i, e) for i, e in enumerate(exprs) if not e.is_constant)

    @classmethod
    def from_spec(cls, spec: Sequence[str | float | int], field: str) -> Trajectory:
        """Compile a scenario list of expressions.

        Args:
            spec: One entry per coordinate, each an expression string in ``t`` or a number.
            field: The scenario field, e.g. ``reference.position``; entry ``i`` is reported as
                ``f"{field}[{i}]"``.

        Returns:
            The compiled trajectory.

        Raises:
            ScenarioError: If ``spec`` is not a non-empty list.
            ExpressionError: If an entry is not an allowed expression (a subclass of
                :class:`~vffnull.errors.ScenarioError`).
        """
        if isinstance(spec, str | bytes | Mapping) or not isinstance(spec, Iterable):
            raise ScenarioError(
                f"{field}: expected a list of expressions of t or numbers, got "
                f"{type(spec).__name__}"
            )
        entries = list(spec)
        if not entries:
            raise ScenarioError(f"{field}: expected a non-empty list of expressions, got []")
        return cls(
            (compile_expression(entry, f"{field}[{i}]") for i, entry in enumerate(entries)),
            field,
        )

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

    @property
    def expressions(self) -> tuple[Expression, ...]:
        """The compiled expressions, one per coordinate."""
        return self._expressions

    @property
    def field(self) -> str:
        """The scenario field the trajectory came from."""
        return self._field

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
            ExpressionError: If a coordinate is undefined or not finite at ``t``.
        """
        jets = [expr.derivatives(t) for expr in self._expressions]
        table = np.array(jets, dtype=float).reshape(self._dim, 3)
        return TrajectoryPoint(table[:, 0].copy(), table[:, 1].copy(), table[:, 2].copy())

    def position_at(self, t: float) -> NDArray[np.float64]:
        """Evaluate only the position at ``t``.

        Args:
            t: Time [s].

        Returns:
            A fresh array of shape ``(dim,)``.

        Raises:
            ExpressionError: If a coordinate is undefined or not finite at ``t``.
        """
        base = self._base
        if base is None:
            base = np.array([0.0 if not e.is_constant else e.value(0.0) for e in self._expressions])
            self._base = base
        out = base.copy()
        for i, expr in self._varying:
            out[i] = expr.value(t)
        return out

    def __len__(self) -> int:
        return self._dim

    def __repr__(self) -> str:
        return f"Trajectory({list(self.texts)!r}, field={self._field!r})"
