"""The evaluation tree of a compiled expression.

Every node offers ``val(t)`` (the value only, the cheap path) and ``jet(t)`` (the value with its
first and second time derivatives, see :mod:`.jets`), and lists its ``children`` for constant
folding. Functions and operators are generic nodes that hold the value rule and the jet rule of
their operation; only division and powers, whose domain checks come in a set order, have their own
classes.
"""

from __future__ import annotations

import math
import operator
from collections.abc import Callable, Sequence
from typing import Any

from vffnull.expressions import jets
from vffnull.expressions.jets import JetTuple

__all__ = [
    "BINARY_OPERATORS",
    "UNARY_FUNCTIONS",
    "Apply",
    "Combine",
    "Const",
    "Div",
    "Extremum",
    "Node",
    "PowConst",
    "PowGeneral",
    "Time",
    "negate",
]

_ValueRule1 = Callable[[float], float]
_JetRule1 = Callable[[JetTuple], JetTuple]
_ValueRule2 = Callable[[float, float], float]
_JetRule2 = Callable[[JetTuple, JetTuple], JetTuple]


class Node:
    """A node of the evaluation tree."""

    __slots__ = ()

    def val(self, t: float) -> float:
        """The value at time ``t`` [s]."""
        raise NotImplementedError

    def jet(self, t: float) -> JetTuple:
        """The value and its first and second time derivatives at time ``t`` [s]."""
        raise NotImplementedError

    def children(self) -> tuple[Node, ...]:
        """The operands."""
        return ()


class Const(Node):
    """A number."""

    __slots__ = ("c", "j")

    def __init__(self, c: float) -> None:
        self.c = c
        self.j: JetTuple = (c, 0.0, 0.0)

    def val(self, t: float) -> float:
        return self.c

    def jet(self, t: float) -> JetTuple:
        return self.j


class Time(Node):
    """The variable ``t``."""

    __slots__ = ()

    def val(self, t: float) -> float:
        return t

    def jet(self, t: float) -> JetTuple:
        return (t, 1.0, 0.0)


class Apply(Node):
    """A function of one operand, or the negation."""

    __slots__ = ("a", "jet_rule", "value_rule")

    def __init__(self, a: Node, value_rule: _ValueRule1, jet_rule: _JetRule1) -> None:
        self.a = a
        self.value_rule = value_rule
        self.jet_rule = jet_rule

    def val(self, t: float) -> float:
        return self.value_rule(self.a.val(t))

    def jet(self, t: float) -> JetTuple:
        return self.jet_rule(self.a.jet(t))

    def children(self) -> tuple[Node, ...]:
        return (self.a,)


class Combine(Node):
    """A binary operator; the left operand is evaluated first."""

    __slots__ = ("a", "b", "jet_rule", "value_rule")

    def __init__(self, a: Node, b: Node, value_rule: _ValueRule2, jet_rule: _JetRule2) -> None:
        self.a = a
        self.b = b
        self.value_rule = value_rule
        self.jet_rule = jet_rule

    def val(self, t: float) -> float:
        return self.value_rule(self.a.val(t), self.b.val(t))

    def jet(self, t: float) -> JetTuple:
        return self.jet_rule(self.a.jet(t), self.b.jet(t))

    def children(self) -> tuple[Node, ...]:
        return (self.a, self.b)


class Div(Combine):
    """``a / b``; for the value alone the divisor is evaluated and checked first."""

    __slots__ = ()

    def __init__(self, a: Node, b: Node) -> None:
        super().__init__(a, b, operator.truediv, jets.div)

    def val(self, t: float) -> float:
        g = self.b.val(t)
        jets.check_divisor(g)
        return self.a.val(t) / g


class PowGeneral(Combine):
    """``a ** b`` with an exponent that depends on ``t``; the base is checked before ``b`` runs."""

    __slots__ = ()

    def __init__(self, a: Node, b: Node) -> None:
        super().__init__(a, b, math.pow, jets.power_general)

    def val(self, t: float) -> float:
        f = self.a.val(t)
        jets.check_positive_base(f)
        return math.pow(f, self.b.val(t))

    def jet(self, t: float) -> JetTuple:
        a = self.a.jet(t)
        jets.check_positive_base(a[0])
        return jets.power_general(a, self.b.jet(t))


class PowConst(Node):
    """``a ** c`` with an exponent ``c`` that does not depend on ``t``."""

    __slots__ = ("a", "c")

    def __init__(self, a: Node, c: float) -> None:
        self.a = a
        self.c = c

    def val(self, t: float) -> float:
        return jets.power_value(self.a.val(t), self.c)

    def jet(self, t: float) -> JetTuple:
        return jets.power(self.a.jet(t), self.c)

    def children(self) -> tuple[Node, ...]:
        return (self.a,)


class Extremum(Node):
    """``min`` or ``max`` of two or more operands."""

    __slots__ = ("args", "pick")

    def __init__(self, args: Sequence[Node], largest: bool) -> None:
        self.args = tuple(args)
        self.pick: Callable[..., Any] = max if largest else min

    def val(self, t: float) -> float:
        return float(self.pick([a.val(t) for a in self.args]))

    def jet(self, t: float) -> JetTuple:
        # Tuples compare lexicographically: ties in value are broken on the first, then the
        # second derivative, which selects the branch that is active just after t.
        result: JetTuple = self.pick([a.jet(t) for a in self.args])
        return result

    def children(self) -> tuple[Node, ...]:
        return self.args


#: The functions of one argument, each as its value rule and its jet rule.
UNARY_FUNCTIONS: dict[str, tuple[_ValueRule1, _JetRule1]] = {
    "sin": (math.sin, jets.sin),
    "cos": (math.cos, jets.cos),
    "tan": (math.tan, jets.tan),
    "exp": (math.exp, jets.exp),
    "log": (jets.log_value, jets.log),
    "sqrt": (jets.sqrt_value, jets.sqrt),
    "abs": (abs, jets.absolute),
}

#: The operators ``+ - * /``, each building its node from the two operands.
BINARY_OPERATORS: dict[str, Callable[[Node, Node], Node]] = {
    "+": lambda a, b: Combine(a, b, operator.add, jets.add),
    "-": lambda a, b: Combine(a, b, operator.sub, jets.sub),
    "*": lambda a, b: Combine(a, b, operator.mul, jets.mul),
    "/": Div,
}


def negate(a: Node) -> Node:
    """The node of ``-a``."""
    return Apply(a, operator.neg, jets.neg)
