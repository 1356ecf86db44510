"""The expression language: its limits, constants and functions, and their summary in words."""

from __future__ import annotations

import math

__all__ = [
    "ALLOWED_CONSTANTS",
    "ALLOWED_FUNCTIONS",
    "ALLOWED_SUMMARY",
    "MAX_DEPTH",
    "MAX_LENGTH",
    "as_float",
]

#: Longest accepted expression text, in characters.
MAX_LENGTH = 2000

#: Deepest accepted nesting of operators and calls in an expression.
MAX_DEPTH = 200

#: The named constants an expression may use, with their values.
ALLOWED_CONSTANTS: dict[str, float] = {"pi": math.pi, "e": math.e}

#: The callable functions, each with its minimal and maximal number of arguments (None: unbounded).
ALLOWED_FUNCTIONS: dict[str, tuple[int, int | None]] = {
    "sin": (1, 1),
    "cos": (1, 1),
    "tan": (1, 1),
    "exp": (1, 1),
    "log": (1, 1),
    "sqrt": (1, 1),
    "abs": (1, 1),
    "min": (2, None),
    "max": (2, None),
}

#: A one-sentence description of the allowed syntax, used in error messages.
ALLOWED_SUMMARY = (
    "allowed are numbers, the variable t, the constants pi and e, the binary operators "
    "+ - * / **, the unary operators + -, parentheses, and calls of sin, cos, tan, exp, log, "
    "sqrt, abs (one argument each) and min, max (two or more arguments)"
)


def as_float(value: float | int) -> float:
    """``float(value)``, or ``inf`` for an integer too large for a float (it is then refused)."""
    try:
        return float(value)
    except OverflowError:
        return math.inf
