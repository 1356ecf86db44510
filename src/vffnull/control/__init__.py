"""The control stage: the controller, its laws, gains and null-space terms.

Terms, Decomposition -> null-space terms (impedance, field, yours) -> law -> torque
"""

from vffnull.control.context import StepContext
from vffnull.control.controller import Controller, ControllerStep
from vffnull.control.gains import Gains
from vffnull.control.laws import LAWS, InverseDynamicsLaw, Law, PaperLaw, make_law
from vffnull.control.terms import (
    FieldTerm,
    ImpedanceTerm,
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
    "Law",
    "NullSpaceTerm",
    "PaperLaw",
    "ReportingTerm",
    "StepContext",
    "TermOutput",
    "make_law",
]
