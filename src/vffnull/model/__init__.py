"""The robot model stage: a URDF (a path, a shipped robot or one of example-robot-data) becomes a
reduced Pinocchio model of the controlled chain with its collision and visual geometry.

    URDF -> checks (yourdfpy) -> Pinocchio model, data, geometry -> Robot (chain, tip, task)
"""

from vffnull.model.example_robots import ExampleRobot, example_robot_names, find_example_robot
from vffnull.model.inspection import compute_default_tip, compute_inspection, format_inspection
from vffnull.model.robot import Robot, load_robot, resolve_urdf
from vffnull.model.state import as_real, check_configuration, check_vector
from vffnull.model.task import Task

__all__ = [
    "ExampleRobot",
    "Robot",
    "Task",
    "as_real",
    "check_configuration",
    "check_vector",
    "compute_default_tip",
    "compute_inspection",
    "example_robot_names",
    "find_example_robot",
    "format_inspection",
    "load_robot",
    "resolve_urdf",
]
