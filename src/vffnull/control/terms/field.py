"""The virtual force field as a null-space term: tau = tau_e = sum_i J_i^T f_i (eq. 29)."""

from __future__ import annotations

import numpy as np

from vffnull.control.context import StepContext
from vffnull.control.terms.base import TermOutput
from vffnull.field import ForceField

__all__ = ["FieldTerm"]


class FieldTerm:
    """The repulsive field of :class:`~vffnull.field.ForceField` on the links.

    Its step result is the field's :class:`~vffnull.field.FieldResult` (distances, witness
    points, forces). Distances the force does not need are deferred unless the step's
    ``read_all`` is set.

    Args:
        field: The force field.
    """

    name = "field"
    reports = True  # (its result is step.reports["field"], and step.field)

    def __init__(self, field: ForceField) -> None:
        self.field = field

    def evaluate(self, ctx: StepContext) -> TermOutput:
        """The field's torque tau_e [N m], (n,), and its result."""
        result = self.field.compute(
            ctx.data, ctx.obstacle_positions, ctx.t, q=None if ctx.read_all else ctx.q
        )
        return TermOutput(result.tau_e, result)

    def torque(self, ctx: StepContext) -> np.ndarray:
        """The field's torque tau_e [N m], (n,)."""
        return self.evaluate(ctx).torque
