"""Null-space terms: joint torques that the controller passes through the null space.

The controller sums its terms' torques tau_k and the law maps them through J_N^T, so none
of them can accelerate the tip. The defaults are the impedance toward q_rest
(:class:`ImpedanceTerm`) and the force field (:class:`FieldTerm`); the repulsion from the
joint limits (:class:`JointLimitTerm`) is added by ``[joint_limits] enabled = true``. A new
term is a class with a ``name`` and a ``torque(ctx) -> (n,)`` method (:class:`NullSpaceTerm`),
in ``control/terms/NAME.py``.
"""

from vffnull.control.terms.base import NullSpaceTerm, ReportingTerm, TermOutput, is_reporting
from vffnull.control.terms.field import FieldTerm
from vffnull.control.terms.impedance import ImpedanceTerm
from vffnull.control.terms.joint_limits import JointLimitTerm

__all__ = [
    "FieldTerm",
    "ImpedanceTerm",
    "JointLimitTerm",
    "NullSpaceTerm",
    "ReportingTerm",
    "TermOutput",
    "is_reporting",
]
