"""What the 3-D view of a run shows: the robot's motion, the obstacles and the field's pairs."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from vffnull.errors import StateError
from vffnull.obstacles.shapes import SHAPES, SIZE_KEYS

if TYPE_CHECKING:
    import pinocchio as pin

__all__ = ["ObstacleShape", "ObstacleTrack", "OverlayFrame", "Overlays", "ReplayData", "ShapeKind"]


#: The obstacle shapes the viewer draws.
ShapeKind = Literal["sphere", "cylinder", "box", "capsule"]


def _float_array(x: ArrayLike, shape: tuple[int | None, ...], what: str) -> NDArray[np.float64]:
    """``x`` as a finite float array of the given shape (None: any length)."""
    a = np.array(x, dtype=float)
    if a.ndim != len(shape) or any(
        s is not None and s != n for s, n in zip(shape, a.shape, strict=False)
    ):
        want = "(" + ", ".join("N" if s is None else str(s) for s in shape) + ")"
        raise StateError(f"{what} must have shape {want}, got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise StateError(f"{what} has non-finite entries")
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class ObstacleShape:
    """The shape of an obstacle, without its motion.

    Cylinders and capsules have their axis along world z (the paper's disk is a thin cylinder
    in the plane of motion ``z = 0``); boxes are axis-aligned. Obstacles translate only.

    Attributes:
        name: Unique name (used in the scene tree and legend).
        shape: ``"sphere"``, ``"cylinder"``, ``"box"`` or ``"capsule"``.
        radius: Radius of a sphere, cylinder or capsule [m]; None for a box.
        length: Full length along z of a cylinder, or of a capsule's straight part between the
            centres of its two hemispherical caps (coal's convention) [m]; None otherwise.
        size: Full side lengths (x, y, z) of a box [m]; None otherwise.
    """

    name: str
    shape: ShapeKind
    radius: float | None
    length: float | None
    size: tuple[float, float, float] | None

    def __post_init__(self) -> None:
        if not self.name or "/" in self.name:
            raise StateError(f"obstacle name must be non-empty without '/': {self.name!r}")
        if self.shape not in SHAPES:  # the shape registry
            raise StateError(f"obstacle {self.name!r}: unknown shape {self.shape!r}")
        why = SHAPES[self.shape].size_problem({k: getattr(self, k) for k in SIZE_KEYS})
        if why is not None:
            raise StateError(f"obstacle {self.name!r}: {why}")
        if self.size is not None:
            object.__setattr__(self, "size", tuple(float(s) for s in self.size))

    def half_extent(self) -> NDArray[np.float64]:
        """Half the axis-aligned extent of the shape, shape (3,) [m]."""
        entry = SHAPES[self.shape]
        sizes = entry.sizes_of({k: getattr(self, k) for k in SIZE_KEYS})
        return np.array(entry.half_extent(sizes))


@dataclass(frozen=True, eq=False)
class ObstacleTrack(ObstacleShape):
    """An obstacle and its motion.

    Attributes:
        positions: Position of the obstacle's centre at each time, shape (T, 3) [m].
    """

    positions: NDArray[np.float64]

    def __post_init__(self) -> None:
        super().__post_init__()
        object.__setattr__(
            self, "positions", _float_array(self.positions, (None, 3), f"{self.name}.positions")
        )


@dataclass(frozen=True, eq=False)
class OverlayFrame:
    """The virtual force field's link-obstacle pairs at one time.

    Attributes:
        witness_link: Closest point on the link, per pair, shape (P, 3) [m].
        witness_obstacle: Closest point on the obstacle, per pair, shape (P, 3) [m].
        force: Force of the field on the link at its witness point, per pair, shape (P, 3) [N].
        active: Whether the pair is within the field's range eta0 (only active pairs are
            drawn), shape (P,).
    """

    witness_link: NDArray[np.float64]
    witness_obstacle: NDArray[np.float64]
    force: NDArray[np.float64]
    active: NDArray[np.bool_]

    def __post_init__(self) -> None:
        act = np.asarray(self.active, dtype=bool).reshape(-1)
        p = act.shape[0]
        for name in ("witness_link", "witness_obstacle", "force"):
            arr = np.nan_to_num(np.asarray(getattr(self, name), dtype=float).reshape(-1, 3))
            if arr.shape[0] != p:
                raise StateError(f"OverlayFrame.{name} must have shape ({p}, 3), got {arr.shape}")
            object.__setattr__(self, name, arr)
        object.__setattr__(self, "active", act)

    @property
    def n_pairs(self) -> int:
        """Number of pairs P."""
        return int(self.active.shape[0])


@dataclass(frozen=True, eq=False)
class Overlays:
    """The virtual force field's link-obstacle pairs over a run.

    Attributes:
        witness_link: Closest point on the link, shape (T, P, 3) [m].
        witness_obstacle: Closest point on the obstacle, shape (T, P, 3) [m].
        force: Force of the field on the link at its witness point, shape (T, P, 3) [N].
        active: Whether the pair is within range eta0 at that time, shape (T, P).
        pair_names: Optional names of the P pairs (e.g. ``"link3-disk"``), for the scene tree.
    """

    witness_link: NDArray[np.float64]
    witness_obstacle: NDArray[np.float64]
    force: NDArray[np.float64]
    active: NDArray[np.bool_]
    pair_names: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        act = np.asarray(self.active, dtype=bool)
        if act.ndim != 2:
            raise StateError(f"Overlays.active must have shape (T, P), got {act.shape}")
        t, p = act.shape
        for name in ("witness_link", "witness_obstacle", "force"):
            arr = np.asarray(getattr(self, name), dtype=float)
            if arr.shape != (t, p, 3):
                raise StateError(f"Overlays.{name} must have shape ({t}, {p}, 3), got {arr.shape}")
            # Inactive pairs may hold NaN (no witness): they are never drawn.
            bad = ~np.all(np.isfinite(arr), axis=2) & act
            if np.any(bad):
                raise StateError(f"Overlays.{name} has non-finite entries for active pairs")
            object.__setattr__(self, name, np.nan_to_num(arr))
        object.__setattr__(self, "active", act)
        names = tuple(str(n) for n in self.pair_names)
        if names and len(names) != p:
            raise StateError(f"Overlays.pair_names must have {p} names, got {len(names)}")
        object.__setattr__(self, "pair_names", names)

    @property
    def n_pairs(self) -> int:
        """Number of pairs P."""
        return int(self.active.shape[1])

    def frame(self, k: int) -> OverlayFrame:
        """The pairs at time index ``k``."""
        return OverlayFrame(
            self.witness_link[k], self.witness_obstacle[k], self.force[k], self.active[k]
        )


@dataclass(frozen=True, eq=False)
class ReplayData:
    """Everything the 3-D view of a run needs.

    Attributes:
        model: The robot's kinematic model.
        visual_model: Its VISUAL geometry model (meshes with absolute paths, or coal shapes).
        t: Sample times, non-decreasing, shape (T,) [s].
        q: Configurations at those times, shape (T, nq) [rad or m].
        obstacles: The obstacles and their positions at the same times.
        reference: World position of the tip's reference at those times, shape (T, 3) [m],
            or None.
        overlays: The field's link-obstacle pairs at those times, or None.
        title: Free text shown in the replay page's title and legend.
    """

    model: pin.Model
    visual_model: pin.GeometryModel
    t: NDArray[np.float64]
    q: NDArray[np.float64]
    obstacles: Sequence[ObstacleTrack] = ()
    reference: NDArray[np.float64] | None = None
    overlays: Overlays | None = None
    title: str = ""

    def __post_init__(self) -> None:
        t = _float_array(self.t, (None,), "t")
        n = t.shape[0]
        if n == 0:
            raise StateError("a replay needs at least one sample")
        if np.any(np.diff(t) < 0):
            raise StateError("t must be non-decreasing")
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "q", _float_array(self.q, (n, int(self.model.nq)), "q"))
        obstacles = tuple(self.obstacles)
        names = [o.name for o in obstacles]
        if len(set(names)) != len(names):
            raise StateError(f"obstacle names must be unique: {names}")
        for o in obstacles:
            if o.positions.shape[0] != n:
                raise StateError(
                    f"obstacle {o.name!r} has {o.positions.shape[0]} positions, not {n}"
                )
        object.__setattr__(self, "obstacles", obstacles)
        if self.reference is not None:
            object.__setattr__(self, "reference", _float_array(self.reference, (n, 3), "reference"))
        if self.overlays is not None and self.overlays.active.shape[0] != n:
            raise StateError(f"overlays have {self.overlays.active.shape[0]} samples, not {n}")

    @property
    def duration(self) -> float:
        """Length of the run [s]."""
        return float(self.t[-1] - self.t[0])


def _as_replay_data(data: Any) -> ReplayData:
    """Accept a ReplayData, or an object with ``to_replay_data()`` / ``replay_data``."""
    if isinstance(data, ReplayData):
        return data
    conv = getattr(data, "to_replay_data", None)
    if callable(conv):
        out = conv()
        if isinstance(out, ReplayData):
            return out
    attr = getattr(data, "replay_data", None)
    if isinstance(attr, ReplayData):
        return attr
    raise TypeError(
        f"expected a ReplayData (or an object with to_replay_data()), got {type(data).__name__}"
    )
