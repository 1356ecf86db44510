"""The checks of :func:`vffnull.sim.simulate`'s arguments, made before the first tick, so that a
mistake is a :class:`~vffnull.errors.ScenarioError` or :class:`~vffnull.errors.StateError`
that names the argument, rather than a run that "diverges" at t = 0 or an exception from
deep inside.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from vffnull.control.controller import Controller
from vffnull.errors import ScenarioError
from vffnull.model.state import as_real, check_configuration
from vffnull.obstacles.obstacle import Obstacle
from vffnull.obstacles.trajectory import Trajectory

__all__ = ["MAX_SUBSTEPS", "MAX_TICKS", "check_simulation", "tick_count_text"]

#: The most control ticks of a run (``duration / control_period``; a scenario's
#: ``duration * controller.rate_hz``).
MAX_TICKS = 10_000_000

#: The most plant steps per control period.
MAX_SUBSTEPS = 1000


def _number(value: object, name: str, condition: str) -> float:
    x = as_real(value)
    if x is None:
        raise ScenarioError(f"simulate: {name} must be a number {condition}, got {value!r}")
    ok = math.isfinite(x) and (x > 0 if condition == "> 0" else x >= 0)
    if not ok:
        raise ScenarioError(f"simulate: {name} must be a finite number {condition}, got {value!r}")
    return x


def _count(value: object, name: str, most: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or not 1 <= value <= most:
        raise ScenarioError(
            f"simulate: {name} must be a whole number in [1, {most:,}], got {value!r}"
        )
    return int(value)


def _describe(o: Obstacle) -> str:
    sizes = ", ".join(f"{k} {v}" for k, v in o.sizes().items())
    return f"{o.name!r} ({o.shape}, {sizes})"


def _trajectory(value: object, name: str, dim: int) -> None:
    if not isinstance(value, Trajectory):
        raise ScenarioError(
            f"simulate: {name} must be a Trajectory (Trajectory.constant, Trajectory.from_spec "
            f"or Trajectory.from_callable), got {type(value).__name__}"
        )
    if value.dim != dim:
        raise ScenarioError(f"simulate: {name} has {value.dim} coordinates, expected {dim}")


def check_simulation(
    controller: Controller,
    q0: object,
    reference: object,
    obstacles: Sequence[Obstacle],
    duration: object,
    control_period: object,
    substeps: object,
    log_every: object,
    settle_time: object,
    force: object,
) -> np.ndarray:
    """Check :func:`~vffnull.sim.simulate`'s arguments; returns q0 as a new float array.

    Raises:
        StateError: q0 is not a configuration of the robot (shape, finiteness, a continuous
            joint's pair off the unit circle).
        ScenarioError: Any other argument out of its range or of the wrong kind; obstacles
            that are not the controller's field's.
    """
    if not isinstance(controller, Controller):
        raise ScenarioError(
            f"simulate: controller must be a Controller (run.controller), got "
            f"{type(controller).__name__}"
        )
    robot = controller.robot
    q = check_configuration(robot.model, q0, "simulate: q0")
    length = _number(duration, "duration [s]", ">= 0")
    period = _number(control_period, "control_period [s]", "> 0")
    ticks = length / period
    if not ticks <= MAX_TICKS:
        raise ScenarioError(
            f"simulate: duration {length:g} s at control_period {period:g} s is "
            f"{tick_count_text(ticks)} control ticks, more than the limit of {MAX_TICKS:,}; "
            f"expected a duration <= {MAX_TICKS * period:g} s at this period"
        )
    _count(substeps, "substeps", MAX_SUBSTEPS)
    _count(log_every, "log_every", MAX_TICKS)
    _number(settle_time, "settle_time [s]", ">= 0")
    _trajectory(reference, "reference", robot.task.dim)
    if force is not None:
        _trajectory(force, "force", 3)
    if isinstance(obstacles, Obstacle) or not isinstance(obstacles, Sequence):
        raise ScenarioError(
            f"simulate: obstacles must be a list of Obstacle, got {type(obstacles).__name__}"
        )
    for i, o in enumerate(obstacles):
        if not isinstance(o, Obstacle):
            raise ScenarioError(
                f"simulate: obstacles[{i}] is a {type(o).__name__}, not an Obstacle"
            )
    field = controller.field
    if field is not None and len(obstacles) != len(field.obstacles):
        names = [o.name for o in field.obstacles]
        raise ScenarioError(
            f"simulate: {len(obstacles)} obstacle(s) given, but the controller's field was "
            f"built for {len(field.obstacles)}: {names} (pass run.obstacles)"
        )
    for i, o in enumerate(obstacles if field is not None else ()):
        own = field.obstacles[i]  # type: ignore[union-attr]
        if (o.name, o.shape, o.sizes()) != (own.name, own.shape, own.sizes()):
            # (the field measures its own shapes: another one would be measured as its own)
            raise ScenarioError(
                f"simulate: obstacles[{i}] is {_describe(o)}, but the controller's field was "
                f"built for {_describe(own)}: pass run.obstacles, or obstacles of the same "
                "names, shapes and sizes (their paths may differ)"
            )
    return np.array(q, dtype=float)


def tick_count_text(ticks: float) -> str:
    """A tick count for messages: in full up to 1e12 (1,000,001), else in scientific notation
    (a 300-digit count says nothing more)."""
    return f"{ticks:,.0f}" if ticks < 1e12 else f"{ticks:.3g}"
