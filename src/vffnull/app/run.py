"""The assembled run: what :func:`vffnull.app.runner.build_run` makes of a scenario.

The summary (:mod:`vffnull.app.summary`), the replay bridge (:mod:`vffnull.app.replay_bridge`)
and the live bridge (:mod:`vffnull.app.live_bridge`) read a :class:`Run`; only the runner
builds one.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vffnull.control.controller import Controller
from vffnull.field import ForceField
from vffnull.model.robot import Robot
from vffnull.obstacles.obstacle import Obstacle
from vffnull.scenario import Scenario

__all__ = ["Run"]


@dataclass(frozen=True)
class Run:
    """A scenario assembled and ready to simulate.

    Attributes:
        scenario: The scenario.
        robot: The robot model.
        obstacles: The obstacles.
        field: The force field (built even when disabled: it measures the clearance).
        controller: The controller.
        q0: Initial configuration, (nq,).
        assembly_time: Wall-clock time [s] the assembly took (loading the robot, unless one
            was given, the checks, the field): on a cold numba cache it includes compiling
            the kernels that the gain check and the field call.
    """

    scenario: Scenario
    robot: Robot
    obstacles: tuple[Obstacle, ...]
    field: ForceField
    controller: Controller
    q0: np.ndarray
    assembly_time: float = 0.0
