"""vffnull: torque control of redundant arms with a virtual force field in the null space."""

from __future__ import annotations

from .errors import (
    DivergenceError,
    ExpressionError,
    ModelError,
    ScenarioError,
    SingularityError,
    StateError,
    VffnullError,
)

__all__ = [
    "DivergenceError",
    "ExpressionError",
    "ModelError",
    "ScenarioError",
    "SingularityError",
    "StateError",
    "VffnullError",
]
