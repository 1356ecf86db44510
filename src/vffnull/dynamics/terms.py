"""Per-step dynamic and kinematic terms of the controlled chain.

One call of :meth:`TermsComputer.compute` runs exactly these Pinocchio algorithms, each once:

1. ``computeJointJacobiansTimeVariation(q, v)``: forward kinematics (joint placements and
   velocities), the joint Jacobians ``data.J`` and their time variation ``data.dJ``;
2. ``updateFramePlacement(tip)``: the tip frame's placement;
3. ``crba(q)``: the mass matrix M;
4. ``computeMinverse(q)``: M^-1;
5. ``computeCoriolisMatrix(q, v)``: C(q, v) with dM/dt = C + C^T;
6. ``computeGeneralizedGravity(q)``: g(q).

The task Jacobian J and its derivative dJ are the task rows of
``getFrameJacobian(tip, LOCAL_WORLD_ALIGNED)`` and ``getFrameJacobianTimeVariation``, read
from the joint Jacobians of step 1.

Pinocchio's bindings return new arrays (copies, not views of its data), and q and v are
copied: every array of a :class:`Terms` is made for that step alone and shares no memory with
the computer's state or with another step (they are left writeable: making a dozen arrays
read-only would cost more than the rest of the record). Bindings that fill only the upper
triangle of M and M^-1 are detected once per robot and symmetrised.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import pinocchio as pin

from vffnull.kernel import all_finite
from vffnull.model.robot import Robot
from vffnull.model.state import UNIT_TOLERANCE, check_configuration, check_vector

__all__ = ["Terms", "TermsComputer"]

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
_F64 = np.dtype(np.float64)


class Terms(NamedTuple):
    """The terms of one control step, all in the world frame; every array is this step's own
    (see the module docstring).

    Attributes:
        q: Configuration, shape (nq,).
        v: Joint velocity [rad/s or m/s], shape (n,).
        M: Mass matrix [kg m^2], shape (n, n), symmetric.
        Minv: Its inverse, shape (n, n), symmetric.
        C: Coriolis matrix, shape (n, n); C v are the Coriolis and centrifugal torques [N m].
        g: Gravity torques [N m], shape (n,).
        J: Task Jacobian [m/rad], shape (m, n) (eq. 1: dx = J v).
        dJ: Its time derivative, shape (m, n).
        J_tip: The full translational Jacobian of the tip, shape (3, n).
        x: Task components of the tip position [m], shape (m,).
        tip_position: The tip position [m], shape (3,).
    """

    q: np.ndarray
    v: np.ndarray
    M: np.ndarray
    Minv: np.ndarray
    C: np.ndarray
    g: np.ndarray
    J: np.ndarray
    dJ: np.ndarray
    J_tip: np.ndarray
    x: np.ndarray
    tip_position: np.ndarray

    @property
    def nle(self) -> np.ndarray:
        """C v + g [N m], shape (n,)."""
        return self.C.dot(self.v) + self.g

    @property
    def dx(self) -> np.ndarray:
        """Task velocity dx = J v [m/s], shape (m,)."""
        return self.J.dot(self.v)

    @property
    def dM(self) -> np.ndarray:
        """dM/dt = C + C^T, shape (n, n)."""
        return self.C + self.C.T


class TermsComputer:
    """Computes :class:`Terms` for a robot; owns the Pinocchio data it fills.

    Args:
        robot: The robot model.
    """

    def __init__(self, robot: Robot) -> None:
        self.robot = robot
        self.model = robot.model
        self.data = robot.model.createData()
        rows = robot.task.rows
        contiguous = rows == tuple(range(rows[0], rows[0] + len(rows)))
        self._rows: slice | list[int] = (
            slice(rows[0], rows[0] + len(rows)) if contiguous else list(rows)
        )
        self._tip = robot.tip_id
        self._symmetrise = not _returns_full_matrices(robot)
        self._continuous = robot.model.nq != robot.model.nv  # (cos, sin) pairs to check

    def compute(self, q: np.ndarray, v: np.ndarray, *, check: bool = True) -> Terms:
        """Run the algorithms listed in the module docstring at (q, v).

        Args:
            q: Configuration, shape (nq,).
            v: Velocity, shape (n,).
            check: Validate the shapes and finiteness of q and v.

        Raises:
            StateError: q or v has the wrong length or non-finite entries, or a continuous
                joint's (cos, sin) pair in q is off the unit circle.
        """
        model, data = self.model, self.data
        if check and _finite_pair(q, v, model.nq, model.nv):
            q, v = q.copy(), v.copy()
        else:
            if check:
                q = check_vector(q, model.nq, "q", "the configuration")
                v = check_vector(v, model.nv, "v", "one velocity per controlled joint")
            q = np.array(q, dtype=float)
            v = np.array(v, dtype=float)
        if check and self._continuous and not pin.isNormalized(model, q, UNIT_TOLERANCE):
            check_configuration(model, q)  # (which names the joints off the unit circle)
        pin.computeJointJacobiansTimeVariation(model, data, q, v)
        tip = pin.updateFramePlacement(model, data, self._tip).translation
        M = pin.crba(model, data, q)
        Minv = pin.computeMinverse(model, data, q)
        if self._symmetrise:
            M = np.triu(M) + np.triu(M, 1).T
            Minv = np.triu(Minv) + np.triu(Minv, 1).T
        C = pin.computeCoriolisMatrix(model, data, q, v)
        g = pin.computeGeneralizedGravity(model, data, q)
        J6 = pin.getFrameJacobian(model, data, self._tip, _LWA)
        dJ6 = pin.getFrameJacobianTimeVariation(model, data, self._tip, _LWA)
        rows = self._rows
        # (positional: the fields' order, q, v, M, Minv, C, g, J, dJ, J_tip, x, tip_position)
        return Terms(q, v, M, Minv, C, g, J6[rows], dJ6[rows], J6[:3], tip[rows], tip)


def _finite_pair(q: object, v: object, nq: int, nv: int) -> bool:
    """Fast check: q and v native float64 vectors of sizes nq and nv with finite entries (any
    other input, even a valid one, takes ``check_vector``'s slower path)."""
    return (
        type(q) is np.ndarray  # (exactly: a masked array, a subclass, takes the checked path)
        and type(v) is np.ndarray
        and q.dtype is _F64
        and v.dtype is _F64
        and q.shape == (nq,)
        and v.shape == (nv,)
        and all_finite(q, v)
    )


def _returns_full_matrices(robot: Robot) -> bool:
    """Whether ``pin.crba`` and ``pin.computeMinverse`` return both triangles (checked once)."""
    model = robot.model
    data = model.createData()
    rng = np.random.default_rng(0)
    q = robot.random_configuration(rng)
    M = pin.crba(model, data, q)
    Minv = pin.computeMinverse(model, data, q)
    return bool(np.array_equal(M, M.T) and np.array_equal(Minv, Minv.T))
