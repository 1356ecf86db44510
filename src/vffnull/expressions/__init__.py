"""Safe scalar functions of time ``t`` with exact first and second time derivatives.

Scenario files describe reference trajectories with short formulas such as
``"0.5 - 0.04*t**3 + 0.06*t**2"`` or ``"2.1 - sin(t - 1)"``. This package turns such a text into an
:class:`Expression` that can be evaluated cheaply, at every control tick, together with its exact
first and second derivatives with respect to ``t``.

Safety: the text is parsed with :func:`ast.parse` (``mode="eval"``) and the resulting syntax tree is
walked against a whitelist of node types. The text is never handed to ``eval``, ``exec`` or a code
compiler; anything outside the whitelist is refused with an
:class:`~vffnull.errors.ExpressionError` that names the scenario field, quotes the text, says what
was found and lists what is allowed.

Allowed: numbers, the variable ``t``, the constants ``pi`` and ``e``, the binary operators
``+ - * / **``, the unary operators ``+ -``, parentheses, and calls of ``sin``, ``cos``, ``tan``,
``exp``, ``log``, ``sqrt``, ``abs`` (one argument each) and ``min``, ``max`` (two or more
arguments).

Derivatives: every node of the compiled tree evaluates to a second-order jet ``(f, f', f'')``
(truncated Taylor arithmetic, i.e. forward-mode automatic differentiation), so the derivatives are
exact up to floating-point rounding; there are no finite differences. ``abs``, ``min`` and ``max``
use the derivative of the active branch; at a tie the branch that is active just after ``t`` is
chosen (ties are broken on the first, then the second derivative).

An expression undefined at some ``t`` (``log(t - 5)`` before 5 s) raises an
:class:`EvaluationError` there (an :class:`~vffnull.errors.ExpressionError`), whose attributes
give the key path, the text, the time and what failed.

Subtrees that do not depend on ``t`` are folded into constants at compile time, so a formula with a
math error that does not depend on ``t`` (``log(-1)``) is refused at compile time.

The modules, one concept each: :mod:`.language` (what is allowed), :mod:`.jets` (the derivative
rules), :mod:`.nodes` (the evaluation tree), :mod:`.messages` (the wording of errors),
:mod:`.parser` (text to tree) and :mod:`.expression` (the public :class:`Expression`).
"""

from __future__ import annotations

from vffnull.expressions.expression import Expression, compile_expression
from vffnull.expressions.jets import Jet
from vffnull.expressions.language import (
    ALLOWED_CONSTANTS,
    ALLOWED_FUNCTIONS,
    ALLOWED_SUMMARY,
    MAX_DEPTH,
    MAX_LENGTH,
)
from vffnull.expressions.messages import EvaluationError

__all__ = [
    "ALLOWED_CONSTANTS",
    "ALLOWED_FUNCTIONS",
    "ALLOWED_SUMMARY",
    "MAX_DEPTH",
    "MAX_LENGTH",
    "EvaluationError",
    "Expression",
    "Jet",
    "compile_expression",
]
