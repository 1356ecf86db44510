"""What the controller checks of its parts when it is built: their kinds
(:func:`check_kinds`), and that they fit the robot and each other (:func:`check_fits`)."""

from __future__ import annotations

from collections.abc import Sequence

from vffnull.control.gains import Gains
from vffnull.control.limits import TorqueLimit
from vffnull.control.terms import FieldTerm
from vffnull.dynamics import SingularityPolicy
from vffnull.errors import ScenarioError
from vffnull.field import ForceField
from vffnull.model.robot import Robot

__all__ = ["check_fits", "check_kinds"]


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
