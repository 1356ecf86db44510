"""Obstacles: primitive shapes translating along trajectories of time.

:mod:`.shapes` is the shape registry (each shape's size keys, coal geometry and viewer
geometry, in one entry), :mod:`.names` the rule of obstacle names, :mod:`.trajectory` the
vector functions of time made of expressions or of Python functions (:mod:`.functions`), and
:mod:`.obstacle` the :class:`Obstacle` record that the field and the simulator read.
"""

from __future__ import annotations

from vffnull.obstacles.functions import CallableError, TimeFunctions
from vffnull.obstacles.names import MAX_NAME_LENGTH, NAME_RULE, name_problem, printable
from vffnull.obstacles.obstacle import Obstacle
from vffnull.obstacles.shapes import SHAPE_SIZES, SHAPES, SIZE_KEYS, Shape, SizeKey, shape_names
from vffnull.obstacles.trajectory import CallableTrajectory, Trajectory, TrajectoryPoint

__all__ = [
    "MAX_NAME_LENGTH",
    "NAME_RULE",
    "SHAPES",
    "SHAPE_SIZES",
    "SIZE_KEYS",
    "CallableError",
    "CallableTrajectory",
    "Obstacle",
    "Shape",
    "SizeKey",
    "TimeFunctions",
    "Trajectory",
    "TrajectoryPoint",
    "name_problem",
    "printable",
    "shape_names",
]
