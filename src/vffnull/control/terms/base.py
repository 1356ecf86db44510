"""The protocol of a null-space term: a joint torque that acts only through the null space."""

from __future__ import annotations

from typing import Any, NamedTuple, Protocol, runtime_checkable

import numpy as np

from vffnull.control.context import StepContext

__all__ = ["NullSpaceTerm", "ReportingTerm", "TermOutput", "is_reporting"]


@runtime_checkable
class NullSpaceTerm(Protocol):
    """A null-space term: a joint torque tau_k [N m], (n,), that the controller passes
    through the null space (F_theta gains J_N^T tau_k), so that it cannot move the tip.

    Attributes:
        name: Unique among the controller's terms (the step's results are keyed by it).
    """

    name: str

    def torque(self, ctx: StepContext) -> np.ndarray:
        """The term's joint torque at this step [N m], (n,)."""
        ...


class TermOutput(NamedTuple):
    """A term's torque and what it wants reported with the step.

    Attributes:
        torque: Joint torque [N m], (n,).
        detail: The term's own result (the field's :class:`~vffnull.field.FieldResult`).
    """

    torque: np.ndarray
    detail: Any


@runtime_checkable
class ReportingTerm(Protocol):
    """A null-space term that also reports a result of its own with each step: it says so
    with ``reports = True`` (a term that only happens to have an ``evaluate`` method is a
    plain term), and the controller calls :meth:`evaluate` instead of :meth:`torque`; the
    result is ``step.reports[name]``.

    Attributes:
        name: Unique among the controller's terms.
        reports: True.
    """

    name: str
    reports: bool

    def torque(self, ctx: StepContext) -> np.ndarray:
        """The term's joint torque at this step [N m], (n,)."""
        ...

    def evaluate(self, ctx: StepContext) -> TermOutput:
        """The torque and the term's result at this step."""
        ...


def is_reporting(term: object) -> bool:
    """Whether ``term`` is a :class:`ReportingTerm`: ``reports`` is True and it has a callable
    ``evaluate``."""
    return getattr(term, "reports", False) is True and callable(getattr(term, "evaluate", None))
