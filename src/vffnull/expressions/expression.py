"""Safe scalar functions of time ``t`` with exact first and second time derivatives.

Scenario files describe reference trajectories with short formulas such as
``"0.5 - 0.04*t**3 + 0.06*t**2"`` or ``"2.1 - sin(t - 1)"``. This module turns such a text into an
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

Subtrees that do not depend on ``t`` are folded into constants at compile time, so a formula with a
math error that does not depend on ``t`` (``log(-1)``) is refused at compile time.
"""

from __future__ import annotations

import ast
import math
from collections.abc import Callable, Sequence
from numbers import Real
from typing import Any, NamedTuple

from .errors import ExpressionError

__all__ = [
    "ALLOWED_CONSTANTS",
    "ALLOWED_FUNCTIONS",
    "ALLOWED_SUMMARY",
    "MAX_DEPTH",
    "MAX_LENGTH",
    "Expression",
    "Jet",
    "compile_expression",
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


_J = tuple[float, float, float]
_ZERO_JET: _J = (0.0, 0.0, 0.0)


class _DomainError(Exception):
    """Raised inside the evaluation tree when an operation is undefined at the current ``t``."""


# --------------------------------------------------------------------------------------------------
# Evaluation tree. Each node offers ``val(t)`` (value only) and ``jet(t)`` (value, d/dt, d2/dt2).
# --------------------------------------------------------------------------------------------------


class _Node:
    __slots__ = ()

    def val(self, t: float) -> float:
        raise NotImplementedError

    def jet(self, t: float) -> _J:
        raise NotImplementedError


class _Const(_Node):
    __slots__ = ("c", "j")

    def __init__(self, c: float) -> None:
        self.c = c
        self.j: _J = (c, 0.0, 0.0)

    def val(self, t: float) -> float:
        return self.c

    def jet(self, t: float) -> _J:
        return self.j


class _Time(_Node):
    __slots__ = ()

    def val(self, t: float) -> float:
        return t

    def jet(self, t: float) -> _J:
        return (t, 1.0, 0.0)


class _Unary(_Node):
    __slots__ = ("a",)

    def __init__(self, a: _Node) -> None:
        self.a = a


class _Binary(_Node):
    __slots__ = ("a", "b")

    def __init__(self, a: _Node, b: _Node) -> None:
        self.a = a
        self.b = b


class _Neg(_Unary):
    __slots__ = ()

    def val(self, t: float) -> float:
        return -self.a.val(t)

    def jet(self, t: float) -> _J:
        f, d1, d2 = self.a.jet(t)
        return (-f, -d1, -d2)


class _Add(_Binary):
    __slots__ = ()

    def val(self, t: float) -> float:
        return self.a.val(t) + self.b.val(t)

    def jet(self, t: float) -> _J:
        f, f1, f2 = self.a.jet(t)
        g, g1, g2 = self.b.jet(t)
        return (f + g, f1 + g1, f2 + g2)


class _Sub(_Binary):
    __slots__ = ()

    def val(self, t: float) -> float:
        return self.a.val(t) - self.b.val(t)

    def jet(self, t: float) -> _J:
        f, f1, f2 = self.a.jet(t)
        g, g1, g2 = self.b.jet(t)
        return (f - g, f1 - g1, f2 - g2)


class _Mul(_Binary):
    __slots__ = ()

    def val(self, t: float) -> float:
        return self.a.val(t) * self.b.val(t)

    def jet(self, t: float) -> _J:
        f, f1, f2 = self.a.jet(t)
        g, g1, g2 = self.b.jet(t)
        return (f * g, f1 * g + f * g1, f2 * g + 2.0 * f1 * g1 + f * g2)


class _Div(_Binary):
    __slots__ = ()

    def val(self, t: float) -> float:
        g = self.b.val(t)
        if g == 0.0:
            raise _DomainError("division by zero")
        return self.a.val(t) / g

    def jet(self, t: float) -> _J:
        f, f1, f2 = self.a.jet(t)
        g, g1, g2 = self.b.jet(t)
        if g == 0.0:
            raise _DomainError("division by zero")
        q = f / g
        q1 = (f1 - q * g1) / g
        q2 = (f2 - 2.0 * q1 * g1 - q * g2) / g
        return (q, q1, q2)


def _pow_value(f: float, c: float) -> float:
    if f < 0.0 and not c.is_integer():
        raise _DomainError(f"negative base {f!r} raised to the non-integer power {c!r}")
    if f == 0.0 and c < 0.0:
        raise _DomainError(f"zero raised to the negative power {c!r}")
    return math.pow(f, c)


class _PowConst(_Node):
    """``a ** c`` with an exponent ``c`` that does not depend on ``t``."""

    __slots__ = ("a", "c", "c1", "c2")

    def __init__(self, a: _Node, c: float) -> None:
        self.a = a
        self.c = c
        self.c1 = c - 1.0
        self.c2 = c * (c - 1.0)

    def val(self, t: float) -> float:
        return _pow_value(self.a.val(t), self.c)

    def jet(self, t: float) -> _J:
        f, f1, f2 = self.a.jet(t)
        c = self.c
        g = _pow_value(f, c)
        if c == 0.0:
            return (g, 0.0, 0.0)
        if c == 1.0:
            return (g, f1, f2)
        if c == 2.0:
            return (g, 2.0 * f * f1, 2.0 * (f1 * f1 + f * f2))
        if f != 0.0:
            p1 = math.pow(f, self.c1)
            p2 = math.pow(f, c - 2.0)
            return (g, c * p1 * f1, self.c2 * p2 * f1 * f1 + c * p1 * f2)
        # f == 0 and c > 0 (c < 0 was refused above, c in {0, 1, 2} is handled above): the terms
        # c f^(c-1) f', c (c-1) f^(c-2) f'^2 and c f^(c-1) f'' vanish or are unbounded.
        if c < 2.0 and (f1 != 0.0 or (f2 != 0.0 and c < 1.0)):
            raise _DomainError(f"the derivatives of x**{c!r} are unbounded at x = 0")
        return (g, 0.0, 0.0)


class _PowGeneral(_Binary):
    """``a ** b`` with an exponent that depends on ``t``, computed as ``exp(b * log(a))``."""

    __slots__ = ()

    def val(self, t: float) -> float:
        f = self.a.val(t)
        if f <= 0.0:
            raise _DomainError(
                f"a power whose exponent depends on t needs a positive base, got {f!r}"
            )
        return math.pow(f, self.b.val(t))

    def jet(self, t: float) -> _J:
        f, f1, f2 = self.a.jet(t)
        if f <= 0.0:
            raise _DomainError(
                f"a power whose exponent depends on t needs a positive base, got {f!r}"
            )
        b, b1, b2 = self.b.jet(t)
        # log(a) as a jet, then h = b * log(a), then exp(h).
        r = f1 / f
        lg, l1, l2 = math.log(f), r, f2 / f - r * r
        h1 = b1 * lg + b * l1
        h2 = b2 * lg + 2.0 * b1 * l1 + b * l2
        g = math.pow(f, b)
        return (g, g * h1, g * (h2 + h1 * h1))


class _Sin(_Unary):
    __slots__ = ()

    def val(self, t: float) -> float:
        return math.sin(self.a.val(t))

    def jet(self, t: float) -> _J:
        f, f1, f2 = self.a.jet(t)
        s = math.sin(f)
        c = math.cos(f)
        return (s, c * f1, c * f2 - s * f1 * f1)


class _Cos(_Unary):
    __slots__ = ()

    def val(self, t: float) -> float:
        return math.cos(self.a.val(t))

    def jet(self, t: float) -> _J:
        f, f1, f2 = self.a.jet(t)
        s = math.sin(f)
        c = math.cos(f)
        return (c, -s * f1, -s * f2 - c * f1 * f1)


class _Tan(_Unary):
    __slots__ = ()

    def val(self, t: float) -> float:
        return math.tan(self.a.val(t))

    def jet(self, t: float) -> _J:
        f, f1, f2 = self.a.jet(t)
        g = math.tan(f)
        sec2 = 1.0 + g * g
        return (g, sec2 * f1, sec2 * (f2 + 2.0 * g * f1 * f1))


class _Exp(_Unary):
    __slots__ = ()

    def val(self, t: float) -> float:
        return math.exp(self.a.val(t))

    def jet(self, t: float) -> _J:
        f, f1, f2 = self.a.jet(t)
        g = math.exp(f)
        return (g, g * f1, g * (f2 + f1 * f1))


class _Log(_Unary):
    __slots__ = ()

    def val(self, t: float) -> float:
        f = self.a.val(t)
        if f <= 0.0:
            raise _DomainError(f"log of the non-positive number {f!r}")
        return math.log(f)

    def jet(self, t: float) -> _J:
        f, f1, f2 = self.a.jet(t)
        if f <= 0.0:
            raise _DomainError(f"log of the non-positive number {f!r}")
        r = f1 / f
        return (math.log(f), r, f2 / f - r * r)


class _Sqrt(_Unary):
    __slots__ = ()

    def val(self, t: float) -> float:
        f = self.a.val(t)
        if f < 0.0:
            raise _DomainError(f"sqrt of the negative number {f!r}")
        return math.sqrt(f)

    def jet(self, t: float) -> _J:
        f, f1, f2 = self.a.jet(t)
        if f < 0.0:
            raise _DomainError(f"sqrt of the negative number {f!r}")
        s = math.sqrt(f)
        if s == 0.0:
            if f1 != 0.0 or f2 != 0.0:
                raise _DomainError("the derivative of sqrt is unbounded at 0")
            return _ZERO_JET
        d1 = f1 / (2.0 * s)
        return (s, d1, (f2 - 2.0 * d1 * d1) / (2.0 * s))


class _Abs(_Unary):
    __slots__ = ()

    def val(self, t: float) -> float:
        return abs(self.a.val(t))

    def jet(self, t: float) -> _J:
        j = self.a.jet(t)
        # Lexicographic comparison: at f == 0 the sign of f' (then f'') picks the branch that is
        # active just after t.
        if j >= _ZERO_JET:
            return j
        return (-j[0], -j[1], -j[2])


class _Extremum(_Node):
    __slots__ = ("args", "pick")

    def __init__(self, args: Sequence[_Node], largest: bool) -> None:
        self.args = tuple(args)
        self.pick: Callable[..., Any] = max if largest else min

    def val(self, t: float) -> float:
        return float(self.pick([a.val(t) for a in self.args]))

    def jet(self, t: float) -> _J:
        # Tuples compare lexicographically: ties in value are broken on the first, then the
        # second derivative, which selects the branch that is active just after t.
        result: _J = self.pick([a.jet(t) for a in self.args])
        return result


_UNARY_FUNCTIONS: dict[str, type[_Unary]] = {
    "sin": _Sin,
    "cos": _Cos,
    "tan": _Tan,
    "exp": _Exp,
    "log": _Log,
    "sqrt": _Sqrt,
    "abs": _Abs,
}

_BINARY_OPERATORS: dict[type[ast.operator], type[_Binary]] = {
    ast.Add: _Add,
    ast.Sub: _Sub,
    ast.Mult: _Mul,
    ast.Div: _Div,
}

_OPERATOR_SYMBOLS: dict[type[ast.AST], str] = {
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


# --------------------------------------------------------------------------------------------------
# Compilation: whitelist walk of the syntax tree.
# --------------------------------------------------------------------------------------------------


class _RefusedError(Exception):
    """A node outside the whitelist, with a description of what was found."""

    def __init__(self, what: str, node: ast.AST | None = None) -> None:
        col = getattr(node, "col_offset", None)
        if col is not None:
            what = f"{what} (column {col + 1})"
        super().__init__(what)


def _describe(node: ast.AST) -> str:
    """Describe a refused syntax node in words, for an error message."""
    if isinstance(node, ast.Name):
        if node.id in ALLOWED_FUNCTIONS:
            return f"the function name {node.id!r} without a call (write e.g. {node.id}(t))"
        return f"the name {node.id!r} (the only variable is t)"
    if isinstance(node, ast.Attribute):
        return f"an attribute access ('.{node.attr}')"
    if isinstance(node, ast.Subscript):
        return "a subscript ('[...]')"
    if isinstance(node, ast.Lambda):
        return "a lambda"
    if isinstance(node, ast.ListComp | ast.SetComp | ast.DictComp | ast.GeneratorExp):
        return "a comprehension"
    if isinstance(node, ast.Constant):
        value = node.value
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
    if isinstance(node, ast.Compare):
        return "a comparison"
    if isinstance(node, ast.BoolOp):
        return "a boolean operator ('and'/'or')"
    if isinstance(node, ast.IfExp):
        return "a conditional expression ('... if ... else ...')"
    if isinstance(node, ast.Starred):
        return "a starred argument ('*...')"
    if isinstance(node, ast.JoinedStr | ast.FormattedValue):
        return "an f-string"
    if isinstance(node, ast.NamedExpr):
        return "an assignment expression (':=')"
    if isinstance(node, ast.List):
        return "a list"
    if isinstance(node, ast.Tuple):
        return "a tuple (a comma outside a function call)"
    if isinstance(node, ast.Dict):
        return "a dict"
    if isinstance(node, ast.Set):
        return "a set"
    if isinstance(node, ast.Await | ast.Yield | ast.YieldFrom):
        return f"an {type(node).__name__.lower()} expression"
    if isinstance(node, ast.Slice):
        return "a slice"
    return f"a {type(node).__name__} node"


class _Compiler:
    """Build the evaluation tree of one parsed expression, refusing anything not whitelisted."""

    def __init__(self) -> None:
        self.depth = 0

    def build(self, node: ast.AST) -> _Node:
        self.depth += 1
        try:
            if self.depth > MAX_DEPTH:
                raise _RefusedError(f"more than {MAX_DEPTH} levels of nesting", node)
            return self._fold(self._build(node))
        finally:
            self.depth -= 1

    @staticmethod
    def _fold(node: _Node) -> _Node:
        """Replace a node whose children are all constants by its constant value."""
        if isinstance(node, _Const | _Time):
            return node
        if isinstance(node, _Unary | _PowConst):
            children: tuple[_Node, ...] = (node.a,)
        elif isinstance(node, _Binary):
            children = (node.a, node.b)
        elif isinstance(node, _Extremum):
            children = node.args
        else:  # pragma: no cover - every node type is listed above
            return node
        if all(isinstance(child, _Const) for child in children):
            value = node.val(0.0)
            if not math.isfinite(value):
                raise _DomainError(f"the constant subexpression evaluates to {value!r}")
            return _Const(float(value))
        return node

    def _build(self, node: ast.AST) -> _Node:
        if isinstance(node, ast.Constant):
            value = node.value
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise _RefusedError(_describe(node), node)
            try:
                number = float(value)
            except OverflowError:
                number = math.inf
            if not math.isfinite(number):
                raise _RefusedError(f"the non-finite number {number!r}", node)
            return _Const(number)
        if isinstance(node, ast.Name):
            if node.id == "t":
                return _Time()
            if node.id in ALLOWED_CONSTANTS:
                return _Const(ALLOWED_CONSTANTS[node.id])
            raise _RefusedError(_describe(node), node)
        if isinstance(node, ast.UnaryOp):
            operand = self.build(node.operand)
            if isinstance(node.op, ast.UAdd):
                return operand
            if isinstance(node.op, ast.USub):
                return _Neg(operand)
            symbol = _OPERATOR_SYMBOLS.get(type(node.op), type(node.op).__name__)
            raise _RefusedError(f"the operator {symbol!r}", node)
        if isinstance(node, ast.BinOp):
            op_type = type(node.op)
            if op_type is not ast.Pow and op_type not in _BINARY_OPERATORS:
                symbol = _OPERATOR_SYMBOLS.get(op_type, op_type.__name__)
                raise _RefusedError(f"the operator {symbol!r}", node)
            left = self.build(node.left)
            right = self.build(node.right)
            if op_type is ast.Pow:
                if isinstance(right, _Const):
                    return _PowConst(left, right.c)
                return _PowGeneral(left, right)
            return _BINARY_OPERATORS[op_type](left, right)
        if isinstance(node, ast.Call):
            return self._build_call(node)
        raise _RefusedError(_describe(node), node)

    def _build_call(self, node: ast.Call) -> _Node:
        func = node.func
        if not isinstance(func, ast.Name):
            if isinstance(func, ast.Attribute):
                raise _RefusedError(f"a call of an attribute ('.{func.attr}(...)')", node)
            raise _RefusedError("a call of something that is not a function name", node)
        name = func.id
        if name not in ALLOWED_FUNCTIONS:
            raise _RefusedError(f"a call of {name!r}, which is not an allowed function", node)
        if node.keywords:
            keyword = node.keywords[0]
            label = f"'{keyword.arg}='" if keyword.arg is not None else "'**...'"
            raise _RefusedError(f"the keyword argument {label} in {name}()", keyword)
        for arg in node.args:
            if isinstance(arg, ast.Starred):
                raise _RefusedError(_describe(arg), arg)
        lowest, highest = ALLOWED_FUNCTIONS[name]
        count = len(node.args)
        if count < lowest or (highest is not None and count > highest):
            if highest == lowest:
                expected = f"exactly {lowest} argument" + ("" if lowest == 1 else "s")
            else:
                expected = f"at least {lowest} arguments"
            plural = "" if count == 1 else "s"
            raise _RefusedError(
                f"{name}() with {count} argument{plural} (it takes {expected})", node
            )
        args = [self.build(arg) for arg in node.args]
        if name in _UNARY_FUNCTIONS:
            return _UNARY_FUNCTIONS[name](args[0])
        return _Extremum(args, largest=(name == "max"))


def _snippet(text: str) -> str:
    """Quote ``text`` for an error message, shortened if very long."""
    if len(text) > 120:
        return repr(text[:100] + "...")
    return repr(text)


def _parse(text: str, field: str) -> _Node:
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
    quoted = _snippet(text)
    if len(text) > MAX_LENGTH:
        raise ExpressionError(
            f"{field}: expression {quoted} is too long ({len(text)} characters, at most "
            f"{MAX_LENGTH}); {ALLOWED_SUMMARY}"
        )
    try:
        tree = ast.parse(text, mode="eval")
    except SyntaxError as exc:
        where = f", column {exc.offset}" if exc.offset else ""
        raise ExpressionError(
            f"{field}: expression {quoted} is not valid syntax ({exc.msg}{where}); "
            f"{ALLOWED_SUMMARY}"
        ) from None
    except (ValueError, RecursionError, MemoryError) as exc:
        raise ExpressionError(
            f"{field}: expression {quoted} cannot be parsed ({exc}); {ALLOWED_SUMMARY}"
        ) from None
    try:
        return _Compiler().build(tree.body)
    except _RefusedError as exc:
        raise ExpressionError(
            f"{field}: expression {quoted} is not an allowed function of time: found {exc}; "
            f"{ALLOWED_SUMMARY}"
        ) from None
    except (_DomainError, ArithmeticError, ValueError) as exc:
        raise ExpressionError(
            f"{field}: expression {quoted} is undefined: {_reason(exc)}"
        ) from None


def _reason(exc: Exception) -> str:
    if isinstance(exc, OverflowError):
        return f"numeric overflow ({exc})"
    if isinstance(exc, ZeroDivisionError):
        return "division by zero"
    return str(exc)


# --------------------------------------------------------------------------------------------------
# Public API
# --------------------------------------------------------------------------------------------------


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
        self._root = _parse(stripped, field)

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
        return isinstance(self._root, _Const)

    def value(self, t: float) -> float:
        """Evaluate the expression.

        Args:
            t: Time [s].

        Returns:
            The value at ``t``.

        Raises:
            ExpressionError: If the expression is undefined at ``t`` (e.g. log of a negative
                number, division by zero) or its value is not finite.
        """
        t = float(t)
        try:
            v = float(self._root.val(t))
        except (_DomainError, ArithmeticError, ValueError) as exc:
            raise self._evaluation_error(t, _reason(exc)) from None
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
            ExpressionError: If the expression or one of its derivatives is undefined or not
                finite at ``t``.
        """
        t = float(t)
        try:
            f, f1, f2 = self._root.jet(t)
        except (_DomainError, ArithmeticError, ValueError) as exc:
            raise self._evaluation_error(t, _reason(exc)) from None
        if not (math.isfinite(f) and math.isfinite(f1) and math.isfinite(f2)):
            raise self._evaluation_error(
                t, f"the value or a derivative is not finite ({f!r}, {f1!r}, {f2!r})"
            )
        return Jet(float(f), float(f1), float(f2))

    def _evaluation_error(self, t: float, reason: str) -> ExpressionError:
        return ExpressionError(
            f"{self._field}: expression {_snippet(self._text)} cannot be evaluated at "
            f"t = {t!r}: {reason}"
        )

    def __repr__(self) -> str:
        return f"Expression({self._text!r}, field={self._field!r})"

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Expression):
            return NotImplemented
        return self._text == other._text and self._field == other._field

    def __hash__(self) -> int:
        return hash((self._text, self._field))

    def __setattr__(self, name: str, value: object) -> None:
        if hasattr(self, "_root"):
            raise AttributeError(f"{type(self).__name__} is immutable")
        object.__setattr__(self, name, value)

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
    try:
        number = float(source)
    except OverflowError:
        number = math.inf
    if not math.isfinite(number):
        raise ExpressionError(f"{field}: expected a finite number, got {number!r}")
    return Expression(_number_text(number), field)
