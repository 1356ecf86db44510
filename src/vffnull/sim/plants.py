"""The simulated plant by name (``sim.plant``): what :func:`~vffnull.sim.simulator.simulate`
integrates between the controller's ticks.

- ``"pinocchio"`` (default): :class:`~vffnull.sim.plant.Plant`, Pinocchio's ABA with RK4;
- ``"mujoco"``: :class:`~vffnull.sim.mujoco_plant.MujocoPlant`, MuJoCo's RK4 on the same URDF
  (an optional dependency: ``pip install vffnull[mujoco]``).

Every plant has the same small interface, :class:`SimPlant`: ``step(t, q, v, tau, h)`` returns
the state (q, v) at t + h in Pinocchio's coordinates, the torque tau held over the step.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Protocol

import numpy as np

from vffnull.errors import ScenarioError
from vffnull.model.robot import Robot
from vffnull.sim.mujoco_plant import MujocoPlant
from vffnull.sim.plant import Plant

__all__ = ["PLANTS", "SimPlant", "make_plant"]

#: the values of ``sim.plant``
PLANTS = ("pinocchio", "mujoco")


class SimPlant(Protocol):
    """What the simulator needs of a plant."""

    def step(
        self,
        t: float,
        q: np.ndarray,
        v: np.ndarray,
        tau: np.ndarray,
        h: float,
        *,
        check: bool = True,
    ) -> tuple[np.ndarray, np.ndarray]:
        """One step of length h [s] from (q, v) at time t [s] under the torque tau [N m], (nv,)
        held over it; returns (q, v) at t + h, (nq,) and (nv,) (new arrays). ``check``: check
        the inputs first (a StateError naming the argument)."""
        ...


def make_plant(
    name: str,
    robot: Robot,
    force: Callable[[float], np.ndarray] | None = None,
    *,
    joint_dynamics: str = "none",
) -> SimPlant:
    """The plant ``name`` (one of :data:`PLANTS`) of the robot.

    Args:
        name: ``sim.plant``.
        robot: The robot model (the plant's robot is the controller's).
        force: External tip force [N] in the world frame as a function of time [s], or None.
        joint_dynamics: ``sim.joint_dynamics``, ``"none"`` or ``"urdf"``.

    Raises:
        ScenarioError: An unknown ``name`` (the message lists the valid ones), MuJoCo not
            installed for ``"mujoco"``, or what the plant's constructor refuses.
        ModelError: MuJoCo cannot build the robot's plant.
    """
    if name not in PLANTS:
        valid = ", ".join(map(repr, PLANTS))
        raise ScenarioError(f"sim.plant = {name!r}; valid: {valid}")
    if name == "mujoco":
        return MujocoPlant(robot, force, joint_dynamics=joint_dynamics)
    return Plant(robot, force, joint_dynamics=joint_dynamics)
