"""Turn an expression text into an evaluation tree, walking its syntax tree against a whitelist.

The text is parsed with :func:`ast.parse` (``mode="eval"``) and never handed to a code compiler.
Every syntax node is checked against the language of :mod:`.language` and becomes a node of
:mod:`.nodes`; subtrees that do not depend on ``t`` are folded into constants on the way, so a
constant part that is undefined (``log(-1)``) is refused here.
"""

from __future__ import annotations

import ast
import math

from vffnull.errors import ExpressionError
from vffnull.expressions.jets import EVALUATION_ERRORS, DomainError
from vffnull.expressions.language import (
    ALLOWED_CONSTANTS,
    ALLOWED_FUNCTIONS,
    ALLOWED_SUMMARY,
    MAX_DEPTH,
    MAX_LENGTH,
    as_float,
)
from vffnull.expressions.messages import OPERATOR_SYMBOLS, RefusedError, describe, quote, reason
from vffnull.expressions.nodes import (
    BINARY_OPERATORS,
    UNARY_FUNCTIONS,
    Apply,
    Const,
    Extremum,
    Node,
    PowConst,
    PowGeneral,
    Time,
    negate,
)

__all__ = ["parse"]


def parse(text: str, field: str) -> Node:
    """Parse and compile ``text`` into an evaluation tree.

    Args:
        text: The expression text, already stripped.
        field: The scenario field, for error messages.

    Returns:
        The root of the evaluation tree.

    Raises:
        ExpressionError: If the text is too long, not valid syntax, outside the whitelist, or has
            a constant part that is undefined.
    """

    def refused(what: str) -> ExpressionError:
        return ExpressionError(f"{field}: expression {quote(text)} {what}; {ALLOWED_SUMMARY}")

    if len(text) > MAX_LENGTH:
        raise refused(f"is too long ({len(text)} characters, at most {MAX_LENGTH})")
    try:
        tree = ast.parse(text, mode="eval")
    except SyntaxError as exc:
        where = f", column {exc.offset}" if exc.offset else ""
        raise refused(f"is not valid syntax ({exc.msg}{where})") from None
    except (ValueError, RecursionError, MemoryError) as exc:
        raise refused(f"cannot be parsed ({exc})") from None
    try:
        return _Compiler(text).build(tree.body)
    except RefusedError as exc:
        raise refused(f"is not an allowed function of time: found {exc}") from None
    except EVALUATION_ERRORS as exc:
        raise ExpressionError(
            f"{field}: expression {quote(text)} is undefined: {reason(exc)}"
        ) from None


def _fold(node: Node) -> Node:
    """Replace a node whose children are all constants by its constant value."""
    if isinstance(node, Const | Time):
        return node
    if all(isinstance(child, Const) for child in node.children()):
        value = node.val(0.0)
        if not math.isfinite(value):
            raise DomainError(f"the constant subexpression evaluates to {value!r}")
        return Const(float(value))
    return node


class _Compiler:
    """Build the evaluation tree of one parsed expression, refusing anything not whitelisted."""

    def __init__(self, text: str = "") -> None:
        self.depth = 0
        self.text = text

    def _operator_column(self, node: ast.BinOp, symbol: str) -> int | None:
        """The 0-based column of a binary operator in a one-line text (the node's own column
        is its left operand's)."""
        start, end = getattr(node.left, "end_col_offset", None), node.right.col_offset
        if start is None or "\n" in self.text:
            return None
        found = self.text.find(symbol, start, end)
        return found if found >= 0 else None

    def build(self, node: ast.AST) -> Node:
        self.depth += 1
        try:
            if self.depth > MAX_DEPTH:
                raise RefusedError(f"more than {MAX_DEPTH} levels of nesting", node)
            return _fold(self._build(node))
        finally:
            self.depth -= 1

    def _build(self, node: ast.AST) -> Node:
        if isinstance(node, ast.Constant):
            return _number(node)
        if isinstance(node, ast.Name):
            if node.id == "t":
                return Time()
            if node.id in ALLOWED_CONSTANTS:
                return Const(ALLOWED_CONSTANTS[node.id])
            raise RefusedError(describe(node), node)
        if isinstance(node, ast.UnaryOp):
            operand = self.build(node.operand)
            if isinstance(node.op, ast.UAdd):
                return operand
            if isinstance(node.op, ast.USub):
                return negate(operand)
            raise RefusedError(f"the operator {_symbol(node.op)!r}", node)
        if isinstance(node, ast.BinOp):
            symbol = _symbol(node.op)
            if symbol != "**" and symbol not in BINARY_OPERATORS:
                hint = " (a power is written **)" if symbol == "^" else ""
                raise RefusedError(
                    f"the operator {symbol!r}{hint}", node, self._operator_column(node, symbol)
                )
            left = self.build(node.left)
            right = self.build(node.right)
            if symbol != "**":
                return BINARY_OPERATORS[symbol](left, right)
            if isinstance(right, Const):
                return PowConst(left, right.c)
            return PowGeneral(left, right)
        if isinstance(node, ast.Call):
            return self._build_call(node)
        raise RefusedError(describe(node), node)

    def _build_call(self, node: ast.Call) -> Node:
        func = node.func
        if not isinstance(func, ast.Name):
            if isinstance(func, ast.Attribute):
                raise RefusedError(f"a call of an attribute ('.{func.attr}(...)')", node)
            raise RefusedError("a call of something that is not a function name", node)
        name = func.id
        if name not in ALLOWED_FUNCTIONS:
            raise RefusedError(f"a call of {name!r}, which is not an allowed function", node)
        if node.keywords:
            keyword = node.keywords[0]
            label = f"'{keyword.arg}='" if keyword.arg is not None else "'**...'"
            raise RefusedError(f"the keyword argument {label} in {name}()", keyword)
        for arg in node.args:
            if isinstance(arg, ast.Starred):
                raise RefusedError(describe(arg), arg)
        lowest, highest = ALLOWED_FUNCTIONS[name]
        count = len(node.args)
        if count < lowest or (highest is not None and count > highest):
            if highest == lowest:
                expected = f"exactly {lowest} argument" + ("" if lowest == 1 else "s")
            else:
                expected = f"at least {lowest} arguments"
            plural = "" if count == 1 else "s"
            raise RefusedError(
                f"{name}() with {count} argument{plural} (it takes {expected})", node
            )
        args = [self.build(arg) for arg in node.args]
        if name in UNARY_FUNCTIONS:
            return Apply(args[0], *UNARY_FUNCTIONS[name])
        return Extremum(args, largest=(name == "max"))


def _symbol(op: ast.AST) -> str:
    """How the operator ``op`` is written."""
    return OPERATOR_SYMBOLS.get(type(op), type(op).__name__)


def _number(node: ast.Constant) -> Const:
    """A finite number literal; any other constant is refused."""
    value = node.value
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise RefusedError(describe(node), node)
    number = as_float(value)
    if not math.isfinite(number):
        raise RefusedError(f"the non-finite number {number!r}", node)
    return Const(number)
