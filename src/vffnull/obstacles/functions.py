"""Python functions of time as a trajectory, for users who script their runs.

``Trajectory.from_callable(position, velocity=None, acceleration=None, dim=..., name=...)``
(a :class:`~vffnull.obstacles.trajectory.CallableTrajectory` over :class:`TimeFunctions`) wraps
a function ``position(t) -> (dim,)`` array-like, and optionally its first and second time
derivatives, where a scenario would hold expressions of ``t``. It serves as a tip reference
or an obstacle's path (:meth:`vffnull.scenario.Scenario.with_reference`,
:meth:`~vffnull.scenario.Scenario.with_obstacle_path`).

Derivatives: the functions given are used as they are. One that is not given is computed by
central finite differences with the step :data:`STEP` (1e-4 s) from the function below it
(the velocity from the position, the acceleration from the velocity if given, else from the
position), so a reference given as a position alone costs three calls of it a tick, at
``t - STEP``, ``t`` and ``t + STEP`` (``-STEP`` too, at the first tick: the function must be
defined there). Their error, for a function smooth on the scale of :data:`STEP`, is its
truncation plus the rounding of the function's values amplified, with
``delta = eps (|x| + |t x'|)`` (``eps`` = 2.2e-16; the ``t x'`` term is the rounding of ``t``):

- velocity: ``STEP**2 / 6 |x'''| + delta / STEP``, about ``1.7e-9 |x'''| + 2.2e-12 delta / eps``;
- acceleration from the position: ``STEP**2 / 12 |x''''| + 4 delta / STEP**2``, about
  ``8.3e-10 |x''''| + 8.9e-8 delta / eps`` (1e-7 m/s^2 for a point 1 m from the origin, near
  t = 0), and from a given velocity ``v``: ``STEP**2 / 6 |x''''| + eps (|v| + |t v'|) / STEP``.

These bounds are checked by tests/test_callables.py against analytic functions. Exact
derivatives, when they are known, are better given; so are expressions of ``t``
(:meth:`Trajectory.from_spec`), whose derivatives are exact.

Checks: a callable is the user's code (it may be slow, stateful or print), so it is not sampled
over the run ahead of time as expressions are: :meth:`TimeFunctions.check_times` calls it
at the first of the times only, to refuse a wrong shape before the run. Every call checks what
comes back; a function that raises, returns something that is not ``dim`` numbers, or returns
a value that is not finite raises :class:`CallableError`, an
:class:`~vffnull.errors.ExpressionError` naming the trajectory, the function and ``t``, with
the function's own exception as its cause. The simulator ends a run on it with status
``"failed"`` and keeps what it logged until then, as for an expression that fails.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from vffnull.errors import ExpressionError, ScenarioError

__all__ = ["STEP", "CallableError", "TimeFunctions"]

STEP = 1e-4
"""Time step [s] of the central differences that stand for a derivative not given."""

Function = Callable[[float], ArrayLike]
_ROLES = ("position", "velocity", "acceleration")


class CallableError(ExpressionError):
    """A Python function of a trajectory that failed, or returned something unusable, at ``t``.

    ``"reference: the Python function 'wave' (the position) cannot be evaluated at t = 0.5 s:
    ValueError: math domain error"``.

    Attributes:
        name: The trajectory's name.
        function: The function's qualified name.
        role: ``"position"``, ``"velocity"`` or ``"acceleration"``.
        t: The time [s].
        reason: What failed.
    """

    def __init__(self, name: str, function: str, role: str, t: float, reason: str) -> None:
        super().__init__(
            f"{name}: the Python function {function!r} (the {role}) cannot be evaluated at "
            f"t = {t!r} s: {reason}"
        )
        self.name, self.function, self.role, self.t, self.reason = name, function, role, t, reason

    def __reduce__(self) -> tuple[type[CallableError], tuple[str, str, str, float, str]]:
        return (CallableError, (self.name, self.function, self.role, self.t, self.reason))


def _qualname(function: object) -> str:
    return str(getattr(function, "__qualname__", None) or type(function).__name__)


class TimeFunctions:
    """A position function of time and the derivatives given, called and checked together.

    Args:
        position: ``position(t)``: ``dim`` numbers [unit] at time ``t`` [s].
        velocity: Its first time derivative [unit/s], or None (central differences).
        acceleration: Its second time derivative [unit/s^2], or None (central differences).
        dim: The number of coordinates (>= 1).
        name: The trajectory's name in error messages.

    Raises:
        ScenarioError: A function that is not callable, or ``dim`` not a whole number >= 1.
    """

    __slots__ = ("dim", "functions", "name", "names")

    def __init__(
        self,
        position: Function,
        velocity: Function | None,
        acceleration: Function | None,
        dim: int,
        name: str,
    ) -> None:
        for role, f in zip(_ROLES, (position, velocity, acceleration), strict=True):
            if (f is not None or role == "position") and not callable(f):
                raise ScenarioError(
                    f"{name}: the {role} must be a function of t, got {type(f).__name__}"
                )
        if isinstance(dim, bool) or not isinstance(dim, int) or dim < 1:
            raise ScenarioError(f"{name}: dim must be a whole number >= 1, got {dim!r}")
        self.functions = (position, velocity, acceleration)
        self.names = tuple(_qualname(f) for f in self.functions)
        self.dim = dim
        self.name = name

    @property
    def texts(self) -> tuple[str, ...]:
        """``function(t)[i]`` for each coordinate (the position function's name)."""
        return tuple(f"{self.names[0]}(t)[{i}]" for i in range(self.dim))

    def _call(self, which: int, t: float) -> NDArray[np.float64]:
        """The function ``which`` (0 position, 1 velocity, 2 acceleration) at ``t``, checked."""
        function = self.functions[which]
        if function is None:  # not reached: the callers check
            raise self._error(which, t, "no such function was given")
        try:
            value = function(t)
        except Exception as exc:
            raise self._error(which, t, f"{type(exc).__name__}: {exc}") from exc
        try:
            array = np.array(value, dtype=float)
        except (TypeError, ValueError) as exc:
            raise self._error(which, t, f"it returned {type(value).__name__}, not numbers") from exc
        if array.shape != (self.dim,):
            if array.shape == () and self.dim == 1:
                return array.reshape(1)
            raise self._error(
                which, t, f"it returned shape {array.shape}, where {self.dim} numbers are expected"
            )
        if not np.isfinite(array).all():
            raise self._error(which, t, f"it returned values that are not finite: {array.tolist()}")
        return array

    def _error(self, which: int, t: float, reason: str) -> CallableError:
        return CallableError(self.name, self.names[which], _ROLES[which], t, reason)

    def evaluate(
        self, t: float
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """Position, velocity and acceleration at ``t``: the functions given, the others by
        central differences (see the module docstring).

        Raises:
            CallableError: A function that raised, or returned something that is not ``dim``
                finite numbers, or differences that are not finite.
        """
        t = float(t)
        position = self._call(0, t)
        _, velocity_f, acceleration_f = self.functions
        velocity = acceleration = position
        if velocity_f is not None:
            velocity = self._call(1, t)
        if velocity_f is None or acceleration_f is None:
            # central differences of the position (or of the given velocity)
            after, before = t + STEP, t - STEP
            hp, hm = after - t, t - before  # the steps as the floats make them
            which = 0 if velocity_f is None else 1
            fp, fm = self._call(which, after), self._call(which, before)
            first = (fp - fm) / (hp + hm)
            if velocity_f is None:
                velocity = first
                if acceleration_f is None:
                    second = hm * fp - (hp + hm) * position + hp * fm
                    acceleration = 2.0 * second / (hp * hm * (hp + hm))
            else:
                acceleration = first
            for k, array in ((1, velocity), (2, acceleration)):
                if not np.isfinite(array).all():
                    raise self._error(which, t, f"the differences for the {_ROLES[k]} overflow")
        if acceleration_f is not None:
            acceleration = self._call(2, t)
        return position, velocity, acceleration

    def position(self, t: float) -> NDArray[np.float64]:
        """The position at ``t`` (a fresh array of shape ``(dim,)``).

        Raises:
            CallableError: See :meth:`evaluate`.
        """
        return self._call(0, float(t))

    def check_times(self, times: Iterable[float], *, derivatives: bool = False) -> None:
        """Call the functions at the first of ``times`` only (see the module docstring).

        Raises:
            CallableError: See :meth:`evaluate`.
        """
        for t in times:
            if derivatives:
                self.evaluate(t)
            else:
                self.position(t)
            return

    def __reduce__(self) -> Any:
        return (TimeFunctions, (*self.functions, self.dim, self.name))
