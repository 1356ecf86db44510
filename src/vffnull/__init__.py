"""vffnull: torque control of redundant arms with a virtual force field in the null space.

The data flow, one package per stage (imports point down the flow only)::

                      expressions (f(t) of reference and obstacles)
                           |
                       obstacles --> field ---+
                                              v
    URDF --> model --> dynamics ---------> control ---------> sim ---------> app, viz
             robot,    terms, null-space   laws, gains,       plant,         summary, npz,
             task      basis,              controller,        simulator,     figures,
                       decomposition       null-space terms   log, metrics   replay, live

``scenario`` (TOML to a :class:`Scenario`) and ``app`` (:func:`build_run`,
:func:`run_scenario`, the command line) sit outside the flow and assemble it; ``kernel``
(numba, no vffnull imports) holds the compiled numeric core under it, ``bench`` times it.
Importing vffnull loads Pinocchio lazily: nothing is computed at import time.
"""

from __future__ import annotations

import importlib
from typing import Any

from vffnull.errors import (
    DivergenceError,
    ExpressionError,
    ModelError,
    ScenarioError,
    SingularityError,
    StateError,
    TermError,
    VffnullError,
)

_LAZY = {
    "Robot": "model.robot",
    "load_robot": "model.robot",
    "Task": "model.task",
    "Terms": "dynamics.terms",
    "TermsComputer": "dynamics.terms",
    "NullSpaceBasis": "dynamics.nullspace",
    "Decomposition": "dynamics.decomposition",
    "SingularityPolicy": "dynamics.singularity",
    "compute_decomposition": "dynamics.decomposition",
    "Gains": "control.gains",
    "ControlTorque": "control.torque",
    "NullSpaceTerm": "control.terms",
    "StepContext": "control.context",
    "LAWS": "control.laws",
    "Controller": "control.controller",
    "ControllerStep": "control.controller",
    "FieldParams": "field",
    "FieldResult": "field",
    "ForceField": "field",
    "Obstacle": "obstacles.obstacle",
    "Trajectory": "obstacles.trajectory",
    "compile_expression": "expressions",
    "Plant": "sim.plant",
    "simulate": "sim.simulator",
    "SimulationResult": "sim.simulator",
    "Scenario": "scenario",
    "load_scenario": "scenario",
    "scenario_from_dict": "scenario",
    "build_run": "app.runner",
    "run_scenario": "app.runner",
    "RunOutput": "app.runner",
    "save_figures": "viz.plots",
    "OutputError": "app.folders",
    "SweepError": "app.sweep.spec",
    "ViewerError": "viz.viewer.commands",
}

__all__ = [
    "LAWS",
    "ControlTorque",
    "Controller",
    "ControllerStep",
    "Decomposition",
    "DivergenceError",
    "ExpressionError",
    "FieldParams",
    "FieldResult",
    "ForceField",
    "Gains",
    "ModelError",
    "NullSpaceBasis",
    "NullSpaceTerm",
    "Obstacle",
    "OutputError",
    "Plant",
    "Robot",
    "RunOutput",
    "Scenario",
    "ScenarioError",
    "SimulationResult",
    "SingularityError",
    "SingularityPolicy",
    "StateError",
    "StepContext",
    "SweepError",
    "Task",
    "TermError",
    "Terms",
    "TermsComputer",
    "Trajectory",
    "VffnullError",
    "ViewerError",
    "build_run",
    "compile_expression",
    "compute_decomposition",
    "load_robot",
    "load_scenario",
    "run_scenario",
    "save_figures",
    "scenario_from_dict",
    "simulate",
]


def __dir__() -> list[str]:
    """The public names too, before their first use imports them (tab completion)."""
    return sorted(set(globals()) | set(__all__))


def __getattr__(name: str) -> Any:
    """Import the public names lazily (``import vffnull`` stays cheap)."""
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'vffnull' has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{module}", __name__), name)
    globals()[name] = value
    return value
