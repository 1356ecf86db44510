"""Obstacles: primitive shapes whose position is a function of time."""

from __future__ import annotations

from dataclasses import dataclass

import coal
import numpy as np

from vffnull.errors import ScenarioError
from vffnull.obstacles.names import NAME_RULE, name_problem
from vffnull.obstacles.shapes import SHAPES, SIZE_KEYS, SizeValue, shape_names
from vffnull.obstacles.trajectory import Trajectory

__all__ = ["POSITION_MAX", "Obstacle"]

#: the largest magnitude of a coordinate [m] of an obstacle's centre (far beyond any
#: workspace; beyond about 1e150 m coal's squared distances overflow and every link would
#: seem in contact)
POSITION_MAX = 1e6


@dataclass(frozen=True)
class Obstacle:
    """A rigid obstacle translating along a trajectory (no rotation).

    The shape and its sizes are checked against the shape registry
    (:data:`~vffnull.obstacles.shapes.SHAPES`): a shape takes exactly its size keys, each a
    length > 0 [m]. Cylinders and capsules have their axis along world z (the paper's disk is a
    cylinder whose axis is normal to the plane of motion).

    Attributes:
        name: Unique name (see :data:`~vffnull.obstacles.names.NAME_RULE`).
        shape: A name of the shape registry: ``"sphere"``, ``"cylinder"``, ``"box"``,
            ``"capsule"``.
        trajectory: Position of the shape's centre [m] as a function of time, dim 3.
        radius: Radius [m] (sphere, cylinder, capsule), else None.
        length: Length along z [m] (cylinder, capsule; the capsule's without its caps), else
            None.
        size: Edge lengths [m] along x, y, z (box), else None.
        color: RGB in [0, 1] for plots and the viewer.

    Raises:
        ScenarioError: An invalid name, an unknown shape, a missing or invalid size, a size the
            shape does not take, a trajectory that is not 3-dimensional, or a fixed position
            with a coordinate beyond ±:data:`POSITION_MAX`.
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
        why = name_problem(self.name)
        if why is not None:
            raise ScenarioError(f"{where}: invalid name: {why}; a name has {NAME_RULE}")
        entry = SHAPES.get(self.shape)
        if entry is None:
            raise ScenarioError(
                f"{where}: shape {self.shape!r}; valid shapes: {', '.join(shape_names())}"
            )
        if not isinstance(self.trajectory, Trajectory):
            raise ScenarioError(
                f"{where}: trajectory must be a Trajectory (Trajectory.constant([x, y, z]), "
                f"Trajectory.from_spec or Trajectory.from_callable), got "
                f"{type(self.trajectory).__name__}"
            )
        if self.trajectory.dim != 3:
            raise ScenarioError(f"{where}: position needs 3 components, got {self.trajectory.dim}")
        if self.trajectory.is_constant:
            at = self.trajectory.position_at(0.0)
            if np.max(np.abs(at)) > POSITION_MAX:
                raise ScenarioError(
                    f"{where}: position {at.tolist()} has a coordinate beyond "
                    f"±{POSITION_MAX:g} m (the field's distances are not reliable out there)"
                )
        why = entry.size_problem(self._given_sizes())
        if why is not None:
            raise ScenarioError(f"{where}: {why}")

    def _given_sizes(self) -> dict[str, object]:
        """Every size field, by size key (None: not given)."""
        return {key: getattr(self, key) for key in SIZE_KEYS}

    def sizes(self) -> dict[str, SizeValue]:
        """The sizes of the shape [m], by size key (a fresh dict): ``{"radius": 0.2}``."""
        return SHAPES[self.shape].sizes_of(self._given_sizes())

    def geometry(self) -> coal.ShapeBase:
        """The coal shape, centred at the origin (from the shape registry)."""
        return SHAPES[self.shape].coal_geometry(self.sizes())

    def position(self, t: float) -> np.ndarray:
        """Centre position [m] at time t [s], shape (3,).

        Raises:
            ExpressionError: If a coordinate is undefined or not finite at ``t``.
        """
        return self.trajectory.position_at(t)
