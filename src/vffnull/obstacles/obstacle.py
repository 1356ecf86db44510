"""Obstacles: primitive shapes whose position is a function of time."""

from __future__ import annotations

from dataclasses import dataclass

import coal
import numpy as np

from vffnull.errors import ScenarioError
from vffnull.obstacles.trajectory import Trajectory

__all__ = ["SHAPES", "Obstacle"]

SHAPES = ("sphere", "cylinder", "box", "capsule")


@dataclass(frozen=True)
class Obstacle:
    """A rigid obstacle translating along a trajectory (no rotation).

    Cylinders and capsules have their axis along world z (the paper's disk is a cylinder whose
    axis is normal to the plane of motion).

    Attributes:
        name: Unique name.
        shape: One of ``SHAPES``.
        trajectory: Position of the shape's centre [m] as a function of time, dim 3.
        radius: Radius [m] (sphere, cylinder, capsule).
        length: Length along z [m] (cylinder, capsule; the capsule's without its caps).
        size: Edge lengths [m] along x, y, z (box).
        color: RGB in [0, 1] for plots and the viewer.
    """

    name: str
    shape: str
    trajectory: Trajectory
    radius: float | None = None
    length: float | None = None
    size: tuple[float, float, float] | None = None
    color: tuple[float, float, float] = (0.85, 0.1, 0.1)

    def __post_init__(self) -> None:
        where = f"obstacle {self.name!r}"
        if self.shape not in SHAPES:
            raise ScenarioError(f"{where}: shape {self.shape!r}; valid shapes: {SHAPES}")
        if self.trajectory.dim != 3:
            raise ScenarioError(f"{where}: position needs 3 components, got {self.trajectory.dim}")
        need = {
            "sphere": ("radius",),
            "cylinder": ("radius", "length"),
            "capsule": ("radius", "length"),
            "box": ("size",),
        }[self.shape]
        for key in need:
            value = getattr(self, key)
            values = value if isinstance(value, tuple) else (value,)
            if value is None or not all(np.isfinite(x) and x > 0 for x in values):
                raise ScenarioError(f"{where}: {self.shape} needs {key} > 0, got {value!r}")

    def geometry(self) -> coal.ShapeBase:
        """The coal shape, centred at the origin."""
        if self.shape == "sphere":
            return coal.Sphere(float(self.radius))  # type: ignore[arg-type]
        if self.shape == "cylinder":
            return coal.Cylinder(float(self.radius), float(self.length))  # type: ignore[arg-type]
        if self.shape == "capsule":
            return coal.Capsule(float(self.radius), float(self.length))  # type: ignore[arg-type]
        assert self.size is not None  # checked in __post_init__
        return coal.Box(*map(float, self.size))

    def position(self, t: float) -> np.ndarray:
        """Centre position [m] at time t [s], shape (3,)."""
        return self.trajectory.position_at(t)
