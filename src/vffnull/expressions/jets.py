"""Second-order jets: a value with its first and second time derivatives, and their rules.

A jet ``(f, f', f'')`` is a truncated Taylor expansion in ``t``; every rule below maps the jets of
the arguments to the jet of the result (forward-mode automatic differentiation), so derivatives are
exact up to floating-point rounding. The rules work on plain tuples (:data:`JetTuple`), which are
cheap to build at every control tick; :class:`Jet` is the named form handed to callers.

Each rule that is undefined somewhere raises :class:`DomainError` there, and the value rule of the
same operation (``*_value``) refuses the same inputs with the same message.
"""

from __future__ import annotations

import math
from typing import NamedTuple

__all__ = [
    "EVALUATION_ERRORS",
    "ZERO",
    "DomainError",
    "Jet",
    "JetTuple",
    "absolute",
    "add",
    "check_divisor",
    "check_positive_base",
    "cos",
    "div",
    "exp",
    "log",
    "log_value",
    "mul",
    "neg",
    "power",
    "power_general",
    "power_value",
    "sin",
    "sqrt",
    "sqrt_value",
    "sub",
    "tan",
]


class Jet(NamedTuple):
    """A value with its first and second time derivatives.

    Attributes:
        value: The value of the expression [unit].
        first: Its first time derivative [unit/s].
        second: Its second time derivative [unit/s^2].
    """

    value: float
    first: float
    second: float


#: ``(value [unit], first [unit/s], second [unit/s^2])``, the working form of a :class:`Jet`.
JetTuple = tuple[float, float, float]

#: The jet of the constant 0.
ZERO: JetTuple = (0.0, 0.0, 0.0)


class DomainError(Exception):
    """Raised inside an evaluation when an operation is undefined at the current ``t``."""


#: What evaluating a formula may raise where it is undefined (or overflows).
EVALUATION_ERRORS = (DomainError, ArithmeticError, ValueError)


# --------------------------------------------------------------------------------------------------
# Domain checks and value rules
# --------------------------------------------------------------------------------------------------


def check_divisor(g: float) -> None:
    """Refuse a zero divisor."""
    if g == 0.0:
        raise DomainError("division by zero")


def check_positive_base(f: float) -> None:
    """Refuse a non-positive base of a power whose exponent depends on ``t``."""
    if f <= 0.0:
        raise DomainError(f"a power whose exponent depends on t needs a positive base, got {f!r}")


def _check_log(f: float) -> None:
    if f <= 0.0:
        raise DomainError(f"log of the non-positive number {f!r}")


def _check_sqrt(f: float) -> None:
    if f < 0.0:
        raise DomainError(f"sqrt of the negative number {f!r}")


def log_value(f: float) -> float:
    """``log(f)`` for ``f > 0``."""
    _check_log(f)
    return math.log(f)


def sqrt_value(f: float) -> float:
    """``sqrt(f)`` for ``f >= 0``."""
    _check_sqrt(f)
    return math.sqrt(f)


def power_value(f: float, c: float) -> float:
    """``f ** c`` for a real result: no negative base with a non-integer ``c``, no ``0 ** -c``."""
    if f < 0.0 and not c.is_integer():
        raise DomainError(f"negative base {f!r} raised to the non-integer power {c!r}")
    if f == 0.0 and c < 0.0:
        raise DomainError(f"zero raised to the negative power {c!r}")
    return math.pow(f, c)


# --------------------------------------------------------------------------------------------------
# Jet rules
# --------------------------------------------------------------------------------------------------


def neg(a: JetTuple) -> JetTuple:
    """``-a``."""
    f, f1, f2 = a
    return (-f, -f1, -f2)


def add(a: JetTuple, b: JetTuple) -> JetTuple:
    """``a + b``."""
    f, f1, f2 = a
    g, g1, g2 = b
    return (f + g, f1 + g1, f2 + g2)


def sub(a: JetTuple, b: JetTuple) -> JetTuple:
    """``a - b``."""
    f, f1, f2 = a
    g, g1, g2 = b
    return (f - g, f1 - g1, f2 - g2)


def mul(a: JetTuple, b: JetTuple) -> JetTuple:
    """``a * b`` (Leibniz rule)."""
    f, f1, f2 = a
    g, g1, g2 = b
    return (f * g, f1 * g + f * g1, f2 * g + 2.0 * f1 * g1 + f * g2)


def div(a: JetTuple, b: JetTuple) -> JetTuple:
    """``a / b`` for ``b != 0``."""
    f, f1, f2 = a
    g, g1, g2 = b
    check_divisor(g)
    q = f / g
    q1 = (f1 - q * g1) / g
    q2 = (f2 - 2.0 * q1 * g1 - q * g2) / g
    return (q, q1, q2)


def power(a: JetTuple, c: float) -> JetTuple:
    """``a ** c`` with a constant exponent ``c``, see :func:`power_value` for the domain."""
    f, f1, f2 = a
    g = power_value(f, c)
    if c == 0.0:
        return (g, 0.0, 0.0)
    if c == 1.0:
        return (g, f1, f2)
    if c == 2.0:
        return (g, 2.0 * f * f1, 2.0 * (f1 * f1 + f * f2))
    if f != 0.0:
        p1 = math.pow(f, c - 1.0)
        p2 = math.pow(f, c - 2.0)
        return (g, c * p1 * f1, c * (c - 1.0) * p2 * f1 * f1 + c * p1 * f2)
    # f == 0 and c > 0 (c < 0 was refused above, c in {0, 1, 2} is handled above): the terms
    # c f^(c-1) f', c (c-1) f^(c-2) f'^2 and c f^(c-1) f'' vanish or are unbounded.
    if c < 2.0 and (f1 != 0.0 or (f2 != 0.0 and c < 1.0)):
        raise DomainError(f"the derivatives of x**{c!r} are unbounded at x = 0")
    return (g, 0.0, 0.0)


def power_general(a: JetTuple, b: JetTuple) -> JetTuple:
    """``a ** b`` as ``exp(b * log(a))``; the base must have passed :func:`check_positive_base`."""
    f, f1, f2 = a
    b0, b1, b2 = b
    # log(a) as a jet, then h = b * log(a), then exp(h).
    r = f1 / f
    lg, l1, l2 = math.log(f), r, f2 / f - r * r
    h1 = b1 * lg + b0 * l1
    h2 = b2 * lg + 2.0 * b1 * l1 + b0 * l2
    g = math.pow(f, b0)
    return (g, g * h1, g * (h2 + h1 * h1))


def sin(a: JetTuple) -> JetTuple:
    """``sin(a)``."""
    f, f1, f2 = a
    s = math.sin(f)
    c = math.cos(f)
    return (s, c * f1, c * f2 - s * f1 * f1)


def cos(a: JetTuple) -> JetTuple:
    """``cos(a)``."""
    f, f1, f2 = a
    s = math.sin(f)
    c = math.cos(f)
    return (c, -s * f1, -s * f2 - c * f1 * f1)


def tan(a: JetTuple) -> JetTuple:
    """``tan(a)``."""
    f, f1, f2 = a
    g = math.tan(f)
    sec2 = 1.0 + g * g
    return (g, sec2 * f1, sec2 * (f2 + 2.0 * g * f1 * f1))


def exp(a: JetTuple) -> JetTuple:
    """``exp(a)``."""
    f, f1, f2 = a
    g = math.exp(f)
    return (g, g * f1, g * (f2 + f1 * f1))


def log(a: JetTuple) -> JetTuple:
    """``log(a)`` for ``a > 0``."""
    f, f1, f2 = a
    _check_log(f)
    r = f1 / f
    return (math.log(f), r, f2 / f - r * r)


def sqrt(a: JetTuple) -> JetTuple:
    """``sqrt(a)`` for ``a >= 0``; at 0 only if ``a`` stays at 0 to second order."""
    f, f1, f2 = a
    _check_sqrt(f)
    s = math.sqrt(f)
    if s == 0.0:
        if f1 != 0.0 or f2 != 0.0:
            raise DomainError("the derivative of sqrt is unbounded at 0")
        return ZERO
    d1 = f1 / (2.0 * s)
    return (s, d1, (f2 - 2.0 * d1 * d1) / (2.0 * s))


def absolute(a: JetTuple) -> JetTuple:
    """``abs(a)``, with the derivatives of the branch that is active just after ``t``."""
    # Lexicographic comparison: at f == 0 the sign of f' (then f'') picks the branch.
    if a >= ZERO:
        return a
    return neg(a)
