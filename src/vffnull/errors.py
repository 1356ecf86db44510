"""The exception hierarchy of vffnull.

Every error that vffnull raises on purpose derives from :class:`VffnullError`, so that a caller
(and the command line) can tell a user mistake from a bug.
"""

from __future__ import annotations

__all__ = [
    "DivergenceError",
    "ExpressionError",
    "ModelError",
    "ScenarioError",
    "SingularityError",
    "StateError",
    "TermError",
    "VffnullError",
]


class VffnullError(Exception):
    """Base class of all the errors vffnull raises on purpose."""


class ModelError(VffnullError):
    """A URDF, robot name, frame, joint or task that cannot make a controllable robot model.

    Attributes:
        argument: Which input of :func:`vffnull.model.robot.load_robot` is at fault: ``"tip"``,
            ``"task"``, ``"locked"``, or None for the URDF / robot name itself.
    """

    def __init__(self, message: str, *, argument: str | None = None) -> None:
        super().__init__(message)
        self.argument = argument


class StateError(VffnullError):
    """A configuration or velocity of the wrong length or with non-finite entries."""


class SingularityError(VffnullError):
    """The task Jacobian lost rank (a kinematic singularity) beyond the damping threshold."""


class ScenarioError(VffnullError):
    """A scenario file or dictionary with a missing, unknown or invalid field."""


class ExpressionError(ScenarioError):
    """A trajectory expression that is not an allowed function of time ``t``."""


class TermError(StateError):
    """A null-space term (or a control law) of the user's that raised, or returned something
    that is not one finite joint torque per joint (the message names the term or the law)."""


class DivergenceError(VffnullError):
    """A simulation step produced a non-finite state or torque."""
