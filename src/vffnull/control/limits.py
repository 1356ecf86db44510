"""A robot's joint and torque limits, and the saturation of the commanded torque.

:class:`JointLimits` holds the position limits of the joints that have them (revolute and
prismatic joints of the URDF; continuous joints have none and are left out). :class:`TorqueLimit`
saturates the law's torque per joint, after the law: tau_i -> clip(tau_i, -limit_i, limit_i).
While a joint is saturated the applied torque is no longer g + J^T F_x + J_N#^T F_theta, so the
task / null-space decoupling is lost: :class:`Saturation` reports the task acceleration that
the applied torque's non-task part then produces, |J M^-1 (tau_applied - tau_task)| [m/s^2]
(the law's own leakage |J M^-1 tau_null| is at round-off).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from vffnull.control.torque import ControlTorque
from vffnull.dynamics import Decomposition
from vffnull.errors import ScenarioError
from vffnull.model.joints import NO_LIMIT, model_efforts
from vffnull.model.robot import Robot

__all__ = ["JointLimits", "Saturation", "TorqueLimit", "urdf_efforts"]


def _ro(a: np.ndarray) -> np.ndarray:
    a.setflags(write=False)
    return a


class JointLimits(NamedTuple):
    """The position limits of the joints that have one (read-only arrays, (k,)).

    Attributes:
        names: The limited joints' names.
        idx_q: Their configuration index (one entry each: revolute or prismatic).
        idx_v: Their velocity index.
        lower: Lower limits [rad or m].
        upper: Upper limits [rad or m].
    """

    names: tuple[str, ...]
    idx_q: np.ndarray
    idx_v: np.ndarray
    lower: np.ndarray
    upper: np.ndarray

    @classmethod
    def from_robot(cls, robot: Robot) -> JointLimits:
        """The limited joints of ``robot`` (finite limits with lower < upper)."""
        joints = [
            j
            for j in robot.joints
            if j.nq == 1
            and math.isfinite(j.lower)
            and math.isfinite(j.upper)
            and abs(j.lower) < NO_LIMIT
            and abs(j.upper) < NO_LIMIT
            and j.lower < j.upper
        ]
        return cls(
            names=tuple(j.name for j in joints),
            idx_q=_ro(np.array([j.idx_q for j in joints], dtype=np.int64)),
            idx_v=_ro(np.array([j.idx_v for j in joints], dtype=np.int64)),
            lower=_ro(np.array([j.lower for j in joints], dtype=float)),
            upper=_ro(np.array([j.upper for j in joints], dtype=float)),
        )

    @property
    def n_limited(self) -> int:
        """How many joints are limited."""
        return len(self.names)

    def margins(self, q: np.ndarray) -> np.ndarray:
        """Distance of each limited joint to its nearer limit [rad or m], (k,); negative
        beyond it."""
        x = np.asarray(q, dtype=float)[self.idx_q]
        return np.minimum(x - self.lower, self.upper - x)


def urdf_efforts(robot: Robot) -> np.ndarray:
    """The URDF's effort limit of each joint [N m or N], (n,); inf where it gives none."""
    return model_efforts(robot.model)


class Saturation(NamedTuple):
    """The torque of a step whose law's torque exceeded a limit (read-only arrays).

    Attributes:
        tau: The applied torque [N m], (n,): the law's, clipped to the limits.
        saturated: Which joints were clipped, (n,) bool.
        leakage: |J M^-1 (tau - tau_task)| [m/s^2]: the task acceleration of the applied
            torque's non-task part (what saturation costs the decoupling).
    """

    tau: np.ndarray
    saturated: np.ndarray
    leakage: float


class TorqueLimit:
    """Per-joint saturation of the commanded torque.

    Args:
        limits: The largest |tau_i| [N m or N], (n,), each > 0 (inf: no limit).
        n: The number of joints (for the message).

    Raises:
        ScenarioError: A wrong length, or a limit that is not > 0.
    """

    def __init__(self, limits: Sequence[float] | np.ndarray, n: int) -> None:
        arr = np.array(limits, dtype=float).reshape(-1)
        if arr.shape != (n,):
            raise ScenarioError(
                f"controller.torque_limit: expected {n} values (one per joint), found {arr.size}"
            )
        if np.any(np.isnan(arr)) or np.any(arr <= 0.0):
            raise ScenarioError(
                f"controller.torque_limit: every limit must be > 0, found {arr.tolist()}"
            )
        self.limits = _ro(arr)
        self._lower = _ro(-arr)

    def apply(self, torque: ControlTorque, dec: Decomposition) -> Saturation | None:
        """The saturated torque, or None when no joint exceeds its limit."""
        tau = torque.tau
        if np.all(np.abs(tau) <= self.limits):
            return None
        applied = np.clip(tau, self._lower, self.limits)
        saturated = applied != tau
        leakage = float(np.linalg.norm(dec.JMinv @ (applied - torque.tau_task)))
        return Saturation(_ro(applied), _ro(saturated), leakage)
