"""Repulsion from the joint limits, a null-space term (``[joint_limits] enabled = true``).

For each joint with position limits [lower, upper] (continuous joints have none and are left
out), at the distances d_lo = q_i - lower and d_hi = upper - q_i [rad or m]:

    tau_i = gain (phi(d_lo) - phi(d_hi)),   phi(d) = S((margin_i - d) / margin_i),
    S(u) = 3 u^2 - 2 u^3 for u in [0, 1], 0 below, 1 above (smoothstep),

with margin_i = min(margin, (upper - lower) / 2). phi is 0 farther than the margin from the
limit, rises with zero slope from there (no jump in torque or in its derivative as a joint
enters the zone), reaches 1 at the limit with zero slope again and stays 1 beyond: the torque is
bounded by ``gain`` [N m or N]. Like every null-space term it acts through J_N^T only, so it
moves the joints within the self-motion of the task and cannot move the tip; a limit that the
task itself requires cannot be kept.
"""

from __future__ import annotations

import numpy as np

from vffnull.control.context import StepContext
from vffnull.control.limits import JointLimits
from vffnull.errors import ScenarioError
from vffnull.model.robot import Robot

__all__ = ["JointLimitTerm", "smoothstep"]


def smoothstep(u: np.ndarray) -> np.ndarray:
    """S(u) = 3 u^2 - 2 u^3 on [0, 1], 0 below, 1 above (elementwise)."""
    c = np.clip(u, 0.0, 1.0)
    return c * c * (3.0 - 2.0 * c)


class JointLimitTerm:
    """Joint-space repulsion from each position limit (module docstring).

    Args:
        robot: The robot (its joints' URDF limits).
        margin: Distance from a limit where the term starts acting [rad or m], > 0.
        gain: The torque at and beyond a limit [N m or N], >= 0.

    Raises:
        ScenarioError: A margin that is not > 0 or a gain that is negative.
    """

    name = "joint_limits"

    def __init__(self, robot: Robot, margin: float, gain: float) -> None:
        if not np.isfinite(margin) or margin <= 0.0:
            raise ScenarioError(f"joint_limits.margin: expected a number > 0, found {margin!r}")
        if not np.isfinite(gain) or gain < 0.0:
            raise ScenarioError(f"joint_limits.gain: expected a number >= 0, found {gain!r}")
        self.limits = JointLimits.from_robot(robot)
        self.margin = float(margin)
        self.gain = float(gain)
        self.nv = robot.nv
        lim = self.limits
        margins = np.minimum(self.margin, 0.5 * (lim.upper - lim.lower))
        self._inv_margin = 1.0 / margins
        #: the joints whose margin is cut to half their range, and that margin [rad or m]
        self.cut_margins: dict[str, float] = {
            name: float(m) for name, m in zip(lim.names, margins, strict=True) if m < self.margin
        }

    @property
    def margins(self) -> np.ndarray:
        """margin_i of each limited joint [rad or m], (k,): the margin, cut to half the
        joint's range (a new array)."""
        return 1.0 / self._inv_margin

    def max_stiffness(self) -> np.ndarray:
        """The term's largest stiffness at each limited joint, -d tau_i / d q_i = 1.5 gain /
        margin_i [N m/rad or N/m], (k,) (S' peaks at 1.5, halfway into the margin; a
        divergence near a limit reports it)."""
        return 1.5 * self.gain * self._inv_margin

    def torque(self, ctx: StepContext) -> np.ndarray:
        """gain (phi(q - lower) - phi(upper - q)) on the limited joints [N m], (n,)."""
        tau = np.zeros(self.nv)
        lim = self.limits
        if not lim.n_limited:
            return tau
        x = ctx.q[lim.idx_q]
        near_lo = smoothstep(1.0 - (x - lim.lower) * self._inv_margin)
        near_hi = smoothstep(1.0 - (lim.upper - x) * self._inv_margin)
        tau[lim.idx_v] = self.gain * (near_lo - near_hi)
        return tau
