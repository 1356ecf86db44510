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

from .errors import (
    DivergenceError,
    ExpressionError,
    ModelError,
    ScenarioError,
    SingularityError,
    StateError,
    VffnullError,
)

_LAZY = {
    "Robot": "robot",
    "load_robot": "robot",
    "Task": "task",
    "Terms": "terms",
    "TermsComputer": "terms",
    "NullSpaceBasis": "nullspace",
    "Decomposition": "decomposition",
    "SingularityPolicy": "decomposition",
    "compute_decomposition": "decomposition",
    "Gains": "control_law",
    "ControlTorque": "control_law",
    "compute_torque": "control_law",
    "Controller": "controller",
    "ControllerStep": "controller",
    "FieldParams": "field",
    "FieldResult": "field",
    "ForceField": "field",
    "Obstacle": "obstacles",
    "Trajectory": "trajectory",
    "compile_expression": "expressions",
    "Plant": "plant",
    "simulate": "simulator",
    "SimulationResult": "simulator",
    "Scenario": "scenario",
    "load_scenario": "scenario",
    "scenario_from_dict": "scenario",
    "build_run": "runner",
    "run_scenario": "runner",
    "RunOutput": "runner",
    "save_figures": "plots",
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
