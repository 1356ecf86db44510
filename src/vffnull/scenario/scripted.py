"""A scenario's reference or obstacle path replaced from Python, for users who script runs.

:meth:`Scenario.with_reference <vffnull.scenario.Scenario.with_reference>` and
:meth:`Scenario.with_obstacle_path <vffnull.scenario.Scenario.with_obstacle_path>` take a
:class:`~vffnull.obstacles.trajectory.Trajectory` (expressions, or
:meth:`~vffnull.obstacles.trajectory.Trajectory.from_callable`) or a bare Python function
``f(t)``, which becomes ``Trajectory.from_callable(f, dim=..., name=<the key path>)`` (its
derivatives by central differences, see :mod:`vffnull.obstacles.functions`).

The new trajectory is checked as the file's would be: its dimension (the task's for the
reference, 3 for an obstacle) and its values over the run (:func:`.limits.check_expressions`;
a Python function is called at the run's start only). The scenario's ``raw`` dictionary gets
the trajectory's texts (``reference(t)[0]`` for a function): it is no longer one that
:func:`~vffnull.scenario.scenario_from_dict` can rebuild.
"""

from __future__ import annotations

import copy
import dataclasses
from collections.abc import Callable
from typing import Any, TypeVar

from numpy.typing import ArrayLike

from vffnull.errors import ScenarioError
from vffnull.obstacles.names import printable
from vffnull.obstacles.trajectory import Trajectory
from vffnull.scenario import limits

# a Scenario (this module does not import specs, which imports it)
_Scenario = TypeVar("_Scenario")

__all__ = ["PathLike", "replace_obstacle_path", "replace_reference"]

PathLike = Trajectory | Callable[[float], ArrayLike]
"""A trajectory, or a Python function of time ``t`` [s] returning its position."""


def _trajectory(path: PathLike, dim: int, key: str, what: str) -> Trajectory:
    if not isinstance(path, Trajectory):
        if not callable(path):
            raise ScenarioError(
                f"{key}: expected a Trajectory or a function of t, got {type(path).__name__}"
            )
        path = Trajectory.from_callable(path, dim=dim, name=key)
    if path.dim != dim:
        raise ScenarioError(f"{key}: expected {dim} coordinates ({what}), got {path.dim}")
    return path


def replace_reference(scenario: _Scenario, reference: PathLike) -> _Scenario:
    """A copy of ``scenario`` whose tip reference [m] is ``reference``.

    Raises:
        ScenarioError: ``reference`` is neither a trajectory nor callable, or its dimension
            is not the task's.
        ExpressionError: It fails at a checked time (an ``EvaluationError`` or a
            ``CallableError``).
    """
    s: Any = scenario
    task = s.robot.task
    path = _trajectory(
        reference, len(task), "reference.position", f"one per component of task {task!r}"
    )
    limits.check_expressions([(path, True)], s.duration, s.controller.rate_hz)
    raw = copy.deepcopy(s.raw)
    raw["reference"]["position"] = list(path.texts)
    return dataclasses.replace(s, reference=path, raw=raw)


def replace_obstacle_path(scenario: _Scenario, name: str, path: PathLike) -> _Scenario:
    """A copy of ``scenario`` whose obstacle ``name`` has its centre [m] on ``path``.

    Raises:
        ScenarioError: No obstacle of that name (the message lists them), or ``path`` is
            neither a trajectory nor callable, or not 3-dimensional.
        ExpressionError: It fails at a checked time.
    """
    s: Any = scenario
    names = [o.name for o in s.obstacles]
    if name not in names:
        listed = ", ".join(repr(n) for n in names) or "none"
        raise ScenarioError(
            f"no obstacle named {printable(repr(name))}; the scenario's obstacles: {listed}"
        )
    i = names.index(name)
    trajectory = _trajectory(path, 3, f"obstacles[{i}].position", "x, y, z")
    limits.check_expressions([(trajectory, False)], s.duration, s.controller.rate_hz)
    raw = copy.deepcopy(s.raw)
    raw["obstacles"][i]["position"] = list(trajectory.texts)
    obstacles = list(s.obstacles)
    obstacles[i] = dataclasses.replace(obstacles[i], position=trajectory)
    return dataclasses.replace(s, obstacles=tuple(obstacles), raw=raw)
