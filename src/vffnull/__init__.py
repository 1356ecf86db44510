"""vffnull: torque control of redundant arms with a virtual force field in the null space.

The data flow, one module per stage::

    URDF -> robot (robot.py) -> per-step terms (terms.py) -> decomposition (nullspace.py,
    decomposition.py) -> control law + force field (control_law.py, field/, controller.py)
    -> plant (plant.py, simulator.py) -> log (log.py) -> summary, plots, viewer

Scenario files (scenario/) and the command line (cli.py) sit outside it and assemble it
(runner.py). Importing vffnull loads Pinocchio lazily: nothing is computed at import time.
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
    "SingularityPolicy": "dynamics.decomposition",
    "compute_decomposition": "dynamics.decomposition",
    "Gains": "control.law_paper",
    "ControlTorque": "control.law_paper",
    "compute_torque": "control.law_paper",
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
}

__all__ = [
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
    "Obstacle",
    "Plant",
    "Robot",
    "RunOutput",
    "Scenario",
    "ScenarioError",
    "SimulationResult",
    "SingularityError",
    "SingularityPolicy",
    "StateError",
    "Task",
    "Terms",
    "TermsComputer",
    "Trajectory",
    "VffnullError",
    "build_run",
    "compile_expression",
    "compute_decomposition",
    "compute_torque",
    "load_robot",
    "load_scenario",
    "run_scenario",
    "save_figures",
    "scenario_from_dict",
    "simulate",
]


def __getattr__(name: str) -> Any:
    """Import the public names lazily (``import vffnull`` stays cheap)."""
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'vffnull' has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{module}", __name__), name)
    globals()[name] = value
    return value
