"""The public face of the package: :class:`Expression` and :func:`compile_expression`."""

from __future__ import annotations

import math
from numbers import Real

from vffnull.errors import ExpressionError
from vffnull.expressions.jets import EVALUATION_ERRORS, Jet
from vffnull.expressions.language import ALLOWED_SUMMARY, as_float
from vffnull.expressions.messages import EvaluationError, reason
from vffnull.expressions.nodes import Const
from vffnull.expressions.parser import parse

__all__ = ["Expression", "compile_expression"]


class Expression:
    """A compiled scalar function of time ``t``.

    Build one with :func:`compile_expression` (which also accepts plain numbers) or directly with
    ``Expression(text, field)``. Instances are immutable, compare equal when text and field are
    equal, and can be pickled (they are recompiled when unpickled).

    Attributes:
        text: The source text of the expression (stripped of surrounding whitespace).
        field: The scenario field the expression came from, e.g. ``reference.position[1]``; it is
            named in every error message.
        is_constant: True if the expression does not depend on ``t``.

    Example:
        >>> x = compile_expression("0.5 - 0.04*t**3 + 0.06*t**2", "reference.position[0]")
        >>> x.derivatives(1.0)
        Jet(value=0.52, first=0.0, second=-0.12)
    """

    __slots__ = ("_field", "_root", "_text")

    def __init__(self, text: str, field: str) -> None:
        """Compile ``text``.

        Args:
            text: The expression, a function of ``t``.
            field: The scenario field, used in error messages.

        Raises:
            ExpressionError: If the text is not an allowed expression.
        """
        if not isinstance(text, str):
            raise ExpressionError(
                f"{field}: expected an expression string, got {type(text).__name__}"
            )
        stripped = text.strip()
        self._text = stripped
        self._field = field
        self._root = parse(stripped, field)

    @property
    def text(self) -> str:
        """The source text of the expression."""
        return self._text

    @property
    def field(self) -> str:
        """The scenario field the expression came from."""
        return self._field

    @property
    def is_constant(self) -> bool:
        """True if the expression does not depend on ``t``."""
        return isinstance(self._root, Const)

    def value(self, t: float) -> float:
        """Evaluate the expression.

        Args:
            t: Time [s].

        Returns:
            The value at ``t``.

        Raises:
            EvaluationError: If the expression is undefined at ``t`` (e.g. log of a negative
                number, division by zero) or its value is not finite (an
                :class:`~vffnull.errors.ExpressionError`).
        """
        t = float(t)
        try:
            v = float(self._root.val(t))
        except EVALUATION_ERRORS as exc:
            raise self._evaluation_error(t, reason(exc)) from None
        if not math.isfinite(v):
            raise self._evaluation_error(t, f"the value is not finite ({v!r})")
        return v

    def derivatives(self, t: float) -> Jet:
        """Evaluate the expression with its exact first and second time derivatives.

        Args:
            t: Time [s].

        Returns:
            ``Jet(value, first, second)``: the value [unit], d/dt [unit/s] and d²/dt² [unit/s²].

        Raises:
            EvaluationError: If the expression or one of its derivatives is undefined or not
                finite at ``t`` (an :class:`~vffnull.errors.ExpressionError`).
        """
        t = float(t)
        try:
            f, f1, f2 = self._root.jet(t)
        except EVALUATION_ERRORS as exc:
            raise self._evaluation_error(t, reason(exc)) from None
        if not (math.isfinite(f) and math.isfinite(f1) and math.isfinite(f2)):
            raise self._evaluation_error(
                t, f"the value or a derivative is not finite ({f!r}, {f1!r}, {f2!r})"
            )
        return Jet(float(f), float(f1), float(f2))

    def _evaluation_error(self, t: float, why: str) -> EvaluationError:
        return EvaluationError(self._field, self._text, t, why)

    def __repr__(self) -> str:
        return f"Expression({self._text!r}, field={self._field!r})"

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Expression):
            return NotImplemented
        return self._text == other._text and self._field == other._field

    def __hash__(self) -> int:
        return hash((self._text, self._field))

    def __setattr__(self, name: str, value: object) -> None:
        # __init__ sets the three slots, _root last; after that the expression is immutable
        if hasattr(self, "_root"):
            raise AttributeError(f"{type(self).__name__} is immutable")
        super().__setattr__(name, value)

    def __reduce__(self) -> tuple[type[Expression], tuple[str, str]]:
        return (Expression, (self._text, self._field))


def _number_text(value: float | int) -> str:
    number = float(value)
    if number.is_integer() and abs(number) < 1e16:
        return str(int(number))
    return repr(number)


def compile_expression(source: str | float | int, field: str) -> Expression:
    """Compile a scenario entry into an :class:`Expression`.

    Args:
        source: An expression string in ``t`` (e.g. ``"2.1 - sin(t - 1)"``) or a plain number,
            which becomes a constant expression.
        field: The scenario field the entry came from, e.g. ``reference.position[1]``; it is named
            in every error message.

    Returns:
        The compiled expression.

    Raises:
        ExpressionError: If ``source`` is neither a string nor a finite real number, or the string
            is not an allowed expression.
    """
    if isinstance(source, str):
        return Expression(source, field)
    if isinstance(source, bool) or not isinstance(source, Real):
        raise ExpressionError(
            f"{field}: expected an expression string or a number, got "
            f"{type(source).__name__} {source!r}; {ALLOWED_SUMMARY}"
        )
    number = as_float(source)
    if not math.isfinite(number):
        raise ExpressionError(f"{field}: expected a finite number, got {number!r}")
    return Expression(_number_text(number), field)
