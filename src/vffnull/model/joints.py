"""Descriptions of the controlled joints of a Pinocchio model."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

__all__ = ["NO_LIMIT", "POSITION_UNITS", "JointInfo", "describe_joint", "model_efforts"]

_AXIS = {"X": (1.0, 0.0, 0.0), "Y": (0.0, 1.0, 0.0), "Z": (0.0, 0.0, 1.0)}

#: an effort or position limit of this magnitude or more counts as "no limit"
NO_LIMIT = 1e300
#: the unit of each joint kind's position
POSITION_UNITS = {"revolute": "rad", "continuous": "rad", "prismatic": "m"}


def model_efforts(model: pin.Model) -> np.ndarray:
    """The URDF's effort limit of each joint of ``model`` [N m or N], (nv,) (a new,
    read-only array); inf where it gives none (0, negative, or of :data:`NO_LIMIT` or more)."""
    effort = np.array(model.effortLimit, dtype=float).copy()
    effort[~np.isfinite(effort) | (effort <= 0.0) | (effort >= NO_LIMIT)] = np.inf
    effort.setflags(write=False)
    return effort


@dataclass(frozen=True)
class JointInfo:
    """One controlled joint.

    Attributes:
        name: Joint name.
        kind: ``"revolute"``, ``"continuous"`` or ``"prismatic"``.
        axis: Unit axis in the joint frame, shape (3,).
        lower: Lower position limit [rad] or [m] (-inf for continuous joints).
        upper: Upper position limit [rad] or [m] (+inf for continuous joints).
        idx_q: Index of its first configuration entry.
        idx_v: Index of its velocity entry.
        nq: Its number of configuration entries (2 for continuous joints).
        pin_type: Pinocchio's short name of the joint model.
    """

    name: str
    kind: str
    axis: tuple[float, float, float]
    lower: float
    upper: float
    idx_q: int
    idx_v: int
    nq: int
    pin_type: str


def describe_joint(model: pin.Model, joint_id: int) -> JointInfo:
    """Describe joint ``joint_id`` of ``model``.

    Raises:
        ValueError: The joint is not a one-degree-of-freedom revolute or prismatic joint.
    """
    jmodel = model.joints[joint_id]
    short = jmodel.shortname()
    if jmodel.nv != 1:
        raise ValueError(f"joint {model.names[joint_id]!r} ({short}) has {jmodel.nv} dofs")
    if "Prismatic" in short or short.startswith("JointModelP"):
        kind = "prismatic"
    elif "Unbounded" in short or short.startswith("JointModelRUB"):
        kind = "continuous"
    else:
        kind = "revolute"
    if short[-1] in _AXIS and "Unaligned" not in short:
        axis = _AXIS[short[-1]]
    else:
        a = np.asarray(jmodel.extract().axis, dtype=float)
        axis = (float(a[0]), float(a[1]), float(a[2]))
    if kind == "continuous":
        lower, upper = -np.inf, np.inf
    else:
        lower = float(model.lowerPositionLimit[jmodel.idx_q])
        upper = float(model.upperPositionLimit[jmodel.idx_q])
        lower = lower if lower > -1e300 else -np.inf
        upper = upper if upper < 1e300 else np.inf
    return JointInfo(
        name=model.names[joint_id],
        kind=kind,
        axis=axis,
        lower=lower,
        upper=upper,
        idx_q=int(jmodel.idx_q),
        idx_v=int(jmodel.idx_v),
        nq=int(jmodel.nq),
        pin_type=short,
    )
