"""What the controller checks of its parts when it is built: their kinds
(:func:`check_kinds`), and that they fit the robot and each other (:func:`check_fits`)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from vffnull.control.gains import Gains
from vffnull.control.limits import TorqueLimit
from vffnull.control.terms import FieldTerm
from vffnull.dynamics import SingularityPolicy
from vffnull.errors import ScenarioError, StateError
from vffnull.field import ForceField
from vffnull.model.robot import Robot

__all__ = ["check_fits", "check_kinds", "check_positions_without_field"]


def check_kinds(
    robot: object, gains: object, field: object, policy: object, torque_limit: object
) -> None:
    """Refuse arguments of the wrong kind, naming them (rather than failing at a step)."""
    kinds: tuple[tuple[str, object, type, str], ...] = (
        ("robot", robot, Robot, "vffnull.load_robot(...)"),
        ("gains", gains, Gains, "vffnull.Gains.from_values(...)"),
        ("field", field, ForceField, "vffnull.ForceField(...) or None"),
        ("policy", policy, SingularityPolicy, "vffnull.SingularityPolicy(...) or None"),
        ("torque_limit", torque_limit, TorqueLimit, "a TorqueLimit or None"),
    )
    for name, value, kind, what in kinds:
        if (value is not None or name in ("robot", "gains")) and not isinstance(value, kind):
            raise ScenarioError(f"Controller: {name} must be {what}, got {type(value).__name__}")


def check_fits(
    robot: Robot,
    field: ForceField | None,
    torque_limit: TorqueLimit | None,
    terms: Sequence[object],
) -> None:
    """Refuse a field of another robot, a field that no term applies, and a torque limit for
    another number of joints."""
    if field is not None:
        if field.model is not robot.model and (
            field.model.nv != robot.nv or field.model.njoints != robot.model.njoints
        ):
            raise ScenarioError(
                f"Controller: the field was built for another robot ({field.model.nv} joints, "
                f"this one has {robot.nv}); build it with ForceField(robot, obstacles, params)"
            )
        if not any(isinstance(t, FieldTerm) and t.field is field for t in terms):
            raise ScenarioError(
                "Controller: a field is given but no null-space term applies it: add "
                "FieldTerm(field) to terms (terms= replaces the default impedance and field "
                "terms), or leave field=None"
            )
    if torque_limit is not None and torque_limit.limits.shape != (robot.nv,):
        raise ScenarioError(
            f"Controller: the torque limit has {torque_limit.limits.shape[0]} entries, the "
            f"robot {robot.nv} joints ({', '.join(robot.joint_names)})"
        )


def check_positions_without_field(positions: object) -> None:
    """Refuse obstacle positions given to a controller without a field that are not a finite
    (k, 3) array of real numbers (the controller does not use them, but a caller who passes
    something else has made a mistake).

    Raises:
        StateError: Not a (k, 3) array of finite real numbers.
    """
    try:
        arr = np.asarray(positions)
        ok = arr.dtype.kind in "fiu" and arr.ndim == 2 and arr.shape[1] == 3
        ok = ok and bool(np.all(np.isfinite(arr)))
    except (TypeError, ValueError):
        ok = False
    if not ok:
        raise StateError(
            "Controller.step: obstacle_positions must be finite numbers of shape (k, 3), one row "
            f"of x, y, z [m] per obstacle, or None (this controller has no field), got "
            f"{positions!r}"[:400]
        )
