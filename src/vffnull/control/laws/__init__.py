"""Control laws behind one protocol (:class:`Law`), registered in :data:`LAWS`.

To add a law: write ``control/laws/NAME.py`` with a class that has a ``name`` and a
``torque(terms, dec, task, tau_in, gains, term_names)`` method, and add it to
:data:`LAWS`; scenarios then accept ``controller.law = "NAME"``.
"""

from __future__ import annotations

from vffnull.control.laws.base import Law
from vffnull.control.laws.inverse_dynamics import InverseDynamicsLaw
from vffnull.control.laws.paper import PaperLaw
from vffnull.errors import ScenarioError

__all__ = ["LAWS", "InverseDynamicsLaw", "Law", "PaperLaw", "make_law"]

#: name -> law class, the one registry of the laws
LAWS: dict[str, type[Law]] = {
    PaperLaw.name: PaperLaw,
    InverseDynamicsLaw.name: InverseDynamicsLaw,
}


def make_law(law: str | Law) -> Law:
    """The law named ``law`` (or ``law`` itself, if it is already a law object).

    Raises:
        ScenarioError: An unknown name (the message lists the valid ones), or an object
            without a ``torque`` method.
    """
    if not isinstance(law, str):
        if not callable(getattr(law, "torque", None)):
            raise ScenarioError(
                f"Controller: law must be a law name ({', '.join(map(repr, LAWS))}) or an "
                f"object with a torque(terms, dec, task, tau_in, gains, term_names) method, "
                f"got {type(law).__name__}"
            )
        return law
    cls = LAWS.get(law)
    if cls is None:
        raise ScenarioError(f"controller.law = {law!r}; valid: {', '.join(map(repr, LAWS))}")
    return cls()
