"""What the 3-D view of a run shows: the robot's motion, the obstacles and the field's pairs.

Each record here is built by its own constructor, which checks and normalises its inputs (to
tuples of floats and read-only float arrays of its own) and exposes them as read-only
properties. The field's pairs (:class:`OverlayFrame`, :class:`Overlays`) live in
:mod:`vffnull.viz.viewer.overlays` and are re-exported here.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from vffnull.errors import StateError
from vffnull.obstacles.shapes import SHAPES, SIZE_KEYS
from vffnull.viz.viewer.overlays import OverlayFrame, Overlays

if TYPE_CHECKING:
    import pinocchio as pin

__all__ = ["ObstacleShape", "ObstacleTrack", "OverlayFrame", "Overlays", "ReplayData", "ShapeKind"]


#: The obstacle shapes the viewer draws.
ShapeKind = Literal["sphere", "cylinder", "box", "capsule"]


def _float_array(x: ArrayLike, shape: tuple[int | None, ...], what: str) -> NDArray[np.float64]:
    """``x`` as a finite, read-only float array of its own, of the given shape (None: any)."""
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


class ObstacleShape:
    """The shape of an obstacle, without its motion.

    Cylinders and capsules have their axis along world z (the paper's disk is a thin cylinder
    in the plane of motion ``z = 0``); boxes are axis-aligned. Obstacles translate only.

    Args:
        name: Unique name (used in the scene tree and legend), non-empty, without ``/``.
        shape: ``"sphere"``, ``"cylinder"``, ``"box"`` or ``"capsule"``.
        radius: Radius of a sphere, cylinder or capsule [m]; None for a box.
        length: Full length along z of a cylinder, or of a capsule's straight part between the
            centres of its two hemispherical caps (coal's convention) [m]; None otherwise.
        size: Full side lengths (x, y, z) of a box [m]; None otherwise.
        color: Its colour, red, green and blue in [0, 1]; None: the style's obstacle colour.

    Raises:
        StateError: A bad name, an unknown shape, sizes the shape does not take, or a colour
            that is not three numbers in [0, 1].
    """

    __slots__ = ("_color", "_length", "_name", "_radius", "_shape", "_size")

    def __init__(
        self,
        name: str,
        shape: ShapeKind,
        radius: float | None,
        length: float | None,
        size: tuple[float, float, float] | None,
        color: Sequence[float] | None = None,
    ) -> None:
        if not name or "/" in name:
            raise StateError(f"obstacle name must be non-empty without '/': {name!r}")
        if shape not in SHAPES:  # the shape registry
            raise StateError(f"obstacle {name!r}: unknown shape {shape!r}")
        given = {"radius": radius, "length": length, "size": size}
        why = SHAPES[shape].size_problem({k: given[k] for k in SIZE_KEYS})
        if why is not None:
            raise StateError(f"obstacle {name!r}: {why}")
        self._name = name
        self._shape: ShapeKind = shape
        self._radius = radius
        self._length = length
        self._size: tuple[float, float, float] | None = None
        if size is not None:
            sx, sy, sz = (float(s) for s in size)
            self._size = (sx, sy, sz)
        self._color: tuple[float, float, float] | None = None
        if color is not None:
            rgb = _float_array(color, (3,), f"{name}.color")
            if not np.all((rgb >= 0.0) & (rgb <= 1.0)):
                raise StateError(f"{name}.color: each entry must be in [0, 1], got {rgb.tolist()}")
            self._color = (float(rgb[0]), float(rgb[1]), float(rgb[2]))

    @property
    def name(self) -> str:
        """Unique name (used in the scene tree and legend)."""
        return self._name

    @property
    def shape(self) -> ShapeKind:
        """``"sphere"``, ``"cylinder"``, ``"box"`` or ``"capsule"``."""
        return self._shape

    @property
    def radius(self) -> float | None:
        """Radius of a sphere, cylinder or capsule [m]; None for a box."""
        return self._radius

    @property
    def length(self) -> float | None:
        """Full length along z of a cylinder or of a capsule's straight part [m]; or None."""
        return self._length

    @property
    def size(self) -> tuple[float, float, float] | None:
        """Full side lengths (x, y, z) of a box [m]; None otherwise."""
        return self._size

    @property
    def color(self) -> tuple[float, float, float] | None:
        """Red, green and blue in [0, 1]; None: the style's obstacle colour."""
        return self._color

    def half_extent(self) -> NDArray[np.float64]:
        """Half the axis-aligned extent of the shape, shape (3,) [m]."""
        entry = SHAPES[self.shape]
        sizes = entry.sizes_of({k: getattr(self, k) for k in SIZE_KEYS})
        return np.array(entry.half_extent(sizes))

    def __repr__(self) -> str:
        sizes = ", ".join(f"{k}={getattr(self, k)!r}" for k in SIZE_KEYS)
        return f"{type(self).__name__}({self.name!r}, {self.shape!r}, {sizes})"


class ObstacleTrack(ObstacleShape):
    """An obstacle and its motion.

    Args:
        name, shape, radius, length, size: As for :class:`ObstacleShape`.
        positions: Position of the obstacle's centre at each time, shape (T, 3) [m]; finite.
        color: As for :class:`ObstacleShape`.

    Raises:
        StateError: As for :class:`ObstacleShape`, or positions of another shape or not finite.
    """

    __slots__ = ("_positions",)

    def __init__(
        self,
        name: str,
        shape: ShapeKind,
        radius: float | None,
        length: float | None,
        size: tuple[float, float, float] | None,
        positions: ArrayLike,
        color: Sequence[float] | None = None,
    ) -> None:
        super().__init__(name, shape, radius, length, size, color)
        self._positions = _float_array(positions, (None, 3), f"{name}.positions")

    @property
    def positions(self) -> NDArray[np.float64]:
        """Position of the obstacle's centre at each time, shape (T, 3) [m], read-only."""
        return self._positions


class ReplayData:
    """Everything the 3-D view of a run needs.

    Args:
        model: The robot's kinematic model.
        visual_model: Its VISUAL geometry model (meshes with absolute paths, or coal shapes).
        t: Sample times, non-decreasing, shape (T,) [s], T >= 1.
        q: Configurations at those times, shape (T, nq) [rad or m].
        obstacles: The obstacles (unique names) and their positions at the same times.
        reference: World position of the tip's reference at those times, shape (T, 3) [m],
            or None.
        overlays: The field's link-obstacle pairs at those times, or None.
        title: Free text shown in the replay page's title and legend.
        ending: How the run ended, for one that did not reach its duration (``"diverged at
            t = 0.004 s: ..."``), shown under the title; ``""`` for a run that did.

    Raises:
        StateError: No sample, decreasing times, arrays of other shapes or not finite, repeated
            obstacle names, or obstacles or overlays with another number of samples.
    """

    __slots__ = (
        "_ending", "_model", "_obstacles", "_overlays", "_q", "_reference", "_t", "_title",
        "_visual",
    )  # fmt: skip

    def __init__(
        self,
        model: pin.Model,
        visual_model: pin.GeometryModel,
        t: ArrayLike,
        q: ArrayLike,
        obstacles: Sequence[ObstacleTrack] = (),
        reference: ArrayLike | None = None,
        overlays: Overlays | None = None,
        title: str = "",
        ending: str = "",
    ) -> None:
        times = _float_array(t, (None,), "t")
        n = times.shape[0]
        if n == 0:
            raise StateError("a replay needs at least one sample")
        if np.any(np.diff(times) < 0):
            raise StateError("t must be non-decreasing")
        qs = _float_array(q, (n, int(model.nq)), "q")
        tracks = tuple(obstacles)
        names = [o.name for o in tracks]
        if len(set(names)) != len(names):
            raise StateError(f"obstacle names must be unique: {names}")
        for o in tracks:
            if o.positions.shape[0] != n:
                raise StateError(
                    f"obstacle {o.name!r} has {o.positions.shape[0]} positions, not {n}"
                )
        ref = None if reference is None else _float_array(reference, (n, 3), "reference")
        if overlays is not None and overlays.active.shape[0] != n:
            raise StateError(f"overlays have {overlays.active.shape[0]} samples, not {n}")
        self._model = model
        self._visual = visual_model
        self._t = times
        self._q = qs
        self._obstacles = tracks
        self._reference = ref
        self._overlays = overlays
        self._title = title
        self._ending = ending

    @property
    def model(self) -> pin.Model:
        """The robot's kinematic model."""
        return self._model

    @property
    def visual_model(self) -> pin.GeometryModel:
        """Its VISUAL geometry model."""
        return self._visual

    @property
    def t(self) -> NDArray[np.float64]:
        """Sample times, non-decreasing, shape (T,) [s], read-only."""
        return self._t

    @property
    def q(self) -> NDArray[np.float64]:
        """Configurations at those times, shape (T, nq) [rad or m], read-only."""
        return self._q

    @property
    def obstacles(self) -> tuple[ObstacleTrack, ...]:
        """The obstacles and their positions at the same times."""
        return self._obstacles

    @property
    def reference(self) -> NDArray[np.float64] | None:
        """World position of the tip's reference, shape (T, 3) [m], read-only; or None."""
        return self._reference

    @property
    def overlays(self) -> Overlays | None:
        """The field's link-obstacle pairs at those times, or None."""
        return self._overlays

    @property
    def title(self) -> str:
        """Free text shown in the replay page's title and legend."""
        return self._title

    @property
    def ending(self) -> str:
        """How the run ended, if it did not reach its duration ("" if it did)."""
        return self._ending

    @property
    def duration(self) -> float:
        """Length of the run [s]."""
        return float(self._t[-1] - self._t[0])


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
