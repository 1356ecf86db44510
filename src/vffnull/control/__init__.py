"""The control stage: the controller, its laws, gains and null-space terms.

Terms, Decomposition -> null-space terms (impedance, field, yours) -> law -> torque
"""

from vffnull.control.context import StepContext
from vffnull.control.controller import Controller, ControllerStep
from vffnull.control.gains import Gains, Omega, Rate
from vffnull.control.laws import LAWS, InverseDynamicsLaw, Law, PaperLaw, make_law
from vffnull.control.limits import JointLimits, Saturation, TorqueLimit, urdf_efforts
from vffnull.control.stability import StabilityEstimate, check_gains, estimate_stability
from vffnull.control.terms import (
    FieldTerm,
    ImpedanceTerm,
    JointLimitTerm,
    NullSpaceTerm,
    ReportingTerm,
    TermOutput,
)
from vffnull.control.torque import ControlTorque

__all__ = [
    "LAWS",
    "ControlTorque",
    "Controller",
    "ControllerStep",
    "FieldTerm",
    "Gains",
    "ImpedanceTerm",
    "InverseDynamicsLaw",
    "JointLimitTerm",
    "JointLimits",
    "Law",
    "NullSpaceTerm",
    "Omega",
    "PaperLaw",
    "Rate",
    "ReportingTerm",
    "Saturation",
    "StabilityEstimate",
    "StepContext",
    "TermOutput",
    "TorqueLimit",
    "check_gains",
    "estimate_stability",
    "make_law",
    "urdf_efforts",
]
