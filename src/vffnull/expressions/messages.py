"""The wording of expression errors: quoted texts, refused syntax and evaluation failures."""

from __future__ import annotations

import ast

from vffnull.errors import ExpressionError
from vffnull.expressions.language import ALLOWED_FUNCTIONS

__all__ = ["OPERATOR_SYMBOLS", "EvaluationError", "RefusedError", "describe", "quote", "reason"]

#: How each operator of Python's syntax is written, for messages.
OPERATOR_SYMBOLS: dict[type[ast.AST], str] = {
    ast.Add: "+",
    ast.Sub: "-",
    ast.Mult: "*",
    ast.Div: "/",
    ast.Pow: "**",
    ast.FloorDiv: "//",
    ast.Mod: "%",
    ast.MatMult: "@",
    ast.LShift: "<<",
    ast.RShift: ">>",
    ast.BitOr: "|",
    ast.BitXor: "^",
    ast.BitAnd: "&",
    ast.UAdd: "+",
    ast.USub: "-",
    ast.Not: "not",
    ast.Invert: "~",
}


class RefusedError(Exception):
    """A node outside the whitelist, with a description of what was found."""

    def __init__(self, what: str, node: ast.AST | None = None, column: int | None = None) -> None:
        col = column if column is not None else getattr(node, "col_offset", None)
        if col is not None:
            what = f"{what} (column {col + 1})"
        super().__init__(what)


class EvaluationError(ExpressionError):
    """An expression that is undefined, or not finite, at a time ``t``.

    The message names the scenario file (if known), the key path, the expression, the time and
    what failed: ``"scenarios/x.toml: obstacles[0].position[1]: expression '1/(t - 0.1)' cannot
    be evaluated at t = 0.1 s: division by zero"``. A simulator that meets one during a run can
    end the run with this message.

    Attributes:
        field: The key path of the expression (``obstacles[0].position[1]``).
        text: The expression's text.
        t: The time [s].
        reason: What failed (``division by zero``, ``log of the non-positive number -4.9``).
        source: The scenario file, or ``""`` if unknown.
    """

    def __init__(self, field: str, text: str, t: float, reason: str, source: str = "") -> None:
        prefix = f"{source}: " if source else ""
        super().__init__(
            f"{prefix}{field}: expression {quote(text)} cannot be evaluated at "
            f"t = {round(t, 9)!r} s: {reason}"
        )
        self.field = field
        self.text = text
        self.t = t
        self.reason = reason
        self.source = source

    def with_source(self, source: str) -> EvaluationError:
        """The same error naming the scenario file ``source`` (itself if it already does)."""
        if not source or self.source:
            return self
        return EvaluationError(self.field, self.text, self.t, self.reason, source)

    def __reduce__(self) -> tuple[type[EvaluationError], tuple[str, str, float, str, str]]:
        return (EvaluationError, (self.field, self.text, self.t, self.reason, self.source))


def quote(text: str) -> str:
    """Quote ``text`` for an error message, shortened if very long."""
    if len(text) > 120:
        return repr(text[:100] + "...")
    return repr(text)


def reason(exc: Exception) -> str:
    """Why an evaluation failed, from the exception it raised."""
    if isinstance(exc, OverflowError):
        return f"numeric overflow ({exc})"
    if isinstance(exc, ZeroDivisionError):
        return "division by zero"
    return str(exc)


def describe(node: ast.AST) -> str:
    """Describe a refused syntax node in words, for an error message."""
    if isinstance(node, ast.Name):
        if node.id in ALLOWED_FUNCTIONS:
            return f"the function name {node.id!r} without a call (write e.g. {node.id}(t))"
        return f"the name {node.id!r} (the only variable is t)"
    if isinstance(node, ast.Attribute):
        return f"an attribute access ('.{node.attr}')"
    if isinstance(node, ast.Constant):
        return _describe_constant(node.value)
    if isinstance(node, ast.Await | ast.Yield | ast.YieldFrom):
        return f"an {type(node).__name__.lower()} expression"
    for kinds, words in _KINDS:
        if isinstance(node, kinds):
            return words
    return f"a {type(node).__name__} node"


def _describe_constant(value: object) -> str:
    if isinstance(value, bool):
        return f"the boolean {value!r}"
    if isinstance(value, str):
        return f"the string {value!r}"
    if isinstance(value, bytes):
        return f"the bytes {value!r}"
    if isinstance(value, complex):
        return f"the complex number {value!r}"
    if value is None:
        return "None"
    if value is Ellipsis:
        return "an ellipsis ('...')"
    return f"the constant {value!r}"


#: The other refused node kinds, in words.
_KINDS: tuple[tuple[type[ast.AST] | tuple[type[ast.AST], ...], str], ...] = (
    (ast.Subscript, "a subscript ('[...]')"),
    (ast.Lambda, "a lambda"),
    ((ast.ListComp, ast.SetComp, ast.DictComp, ast.GeneratorExp), "a comprehension"),
    (ast.Compare, "a comparison"),
    (ast.BoolOp, "a boolean operator ('and'/'or')"),
    (ast.IfExp, "a conditional expression ('... if ... else ...')"),
    (ast.Starred, "a starred argument ('*...')"),
    ((ast.JoinedStr, ast.FormattedValue), "an f-string"),
    (ast.NamedExpr, "an assignment expression (':=')"),
    (ast.List, "a list"),
    (ast.Tuple, "a tuple (a comma outside a function call)"),
    (ast.Dict, "a dict"),
    (ast.Set, "a set"),
    (ast.Slice, "a slice"),
)
