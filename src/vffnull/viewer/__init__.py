"""3-D view of a run: the robot, the moving obstacles, the tip's reference and the field.

The simulation fills a :class:`ReplayData` (robot model and visual geometry, the configurations
over time, :class:`ObstacleTrack` s, the reference, and the :class:`Overlays` of the virtual
force field: for each link-obstacle pair within range, the two witness points and the force).
That data can be

* written to a self-contained HTML page that plays the run (:func:`save_replay`, in
  :mod:`vffnull.replay`),
* shown in a meshcat viewer, e.g. from a notebook (:func:`show`),
* or streamed step by step while the simulation runs (:class:`LiveViewer`).

The scene lives under ``/meshcat/vffnull`` in meshcat's tree: ``robot/<geometry>``,
``obstacles/<name>``, ``reference`` and ``field/<pair>/{segment,shaft,head}``. Witness
segments are drawn as thin cylinders between the witness points, forces as arrows starting
at the link's witness point, ``ViewerStyle.force_scale`` metres long per newton.

Nothing is imported from meshcat (slow: it pulls in zmq, tornado, IPython and PIL) before
it is needed.
"""

from __future__ import annotations

import atexit
import contextlib
import io
import math
import os
import selectors
import signal
import subprocess
import sys
import tempfile
import time
import warnings
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from vffnull.camera import CameraView, bounding_box, detect_plane, frame_scene
from vffnull.errors import StateError, VffnullError

if TYPE_CHECKING:
    import pinocchio as pin

__all__ = [
    "RGBA",
    "ROOT_PATH",
    "LiveViewer",
    "ObstacleShape",
    "ObstacleTrack",
    "OverlayFrame",
    "Overlays",
    "ReplayData",
    "ShapeKind",
    "ViewerError",
    "ViewerStyle",
    "auto_force_scale",
    "capsule_mesh",
    "format_force_scale",
    "sample_frames",
    "save_replay",
    "show",
]

#: Root of vffnull's objects in meshcat's scene tree.
ROOT_PATH = "/meshcat/vffnull"

#: A colour: red, green, blue, alpha, each in [0, 1].
RGBA = tuple[float, float, float, float]

#: The obstacle shapes the viewer draws.
ShapeKind = Literal["sphere", "cylinder", "box", "capsule"]

_SHAPES = ("sphere", "cylinder", "box", "capsule")


class ViewerError(VffnullError):
    """The viewer could not start, talk to its server, or draw a geometry."""


# --------------------------------------------------------------------------------------------
# Data interface
# --------------------------------------------------------------------------------------------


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
        if self.shape not in _SHAPES:
            raise StateError(f"obstacle {self.name!r}: unknown shape {self.shape!r}")
        need_r = self.shape in ("sphere", "cylinder", "capsule")
        need_l = self.shape in ("cylinder", "capsule")
        if need_r and (self.radius is None or not self.radius > 0):
            raise StateError(f"obstacle {self.name!r} ({self.shape}) needs a radius > 0")
        if need_l and (self.length is None or not self.length >= 0):
            raise StateError(f"obstacle {self.name!r} ({self.shape}) needs a length >= 0")
        if self.shape == "box":
            if self.size is None or len(self.size) != 3 or not all(s > 0 for s in self.size):
                raise StateError(f"obstacle {self.name!r} (box) needs a size of 3 lengths > 0")
            object.__setattr__(self, "size", tuple(float(s) for s in self.size))

    def half_extent(self) -> NDArray[np.float64]:
        """Half the axis-aligned extent of the shape, shape (3,) [m]."""
        if self.shape == "box":
            assert self.size is not None
            return 0.5 * np.asarray(self.size, dtype=float)
        r = float(self.radius or 0.0)
        if self.shape == "sphere":
            return np.array([r, r, r])
        half_len = 0.5 * float(self.length or 0.0)
        return np.array([r, r, half_len + (r if self.shape == "capsule" else 0.0)])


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


@dataclass(frozen=True)
class ViewerStyle:
    """How the scene looks.

    Attributes:
        force_scale: Length of a force arrow per newton [m/N]; None picks a round value so
            that the largest force of a replay is drawn about 30 % of the scene's size (live:
            0.01 m/N).
        robot_color: Colour of all robot geometries; None uses each ``GeometryObject.meshColor``
            (Collada meshes keep their own materials unless the geometry overrides its material,
            as pinocchio's meshcat viewer does).
        obstacle_color: Colour of the obstacles.
        reference_color: Colour of the reference point.
        segment_color: Colour of the witness segments.
        force_color: Colour of the force arrows.
        reference_radius: Radius of the reference sphere [m].
        segment_radius: Radius of the witness segments [m].
        arrow_radius: Radius of the force arrows' shafts [m] (heads are 2.2 times wider).
        meshes: ``"file"`` embeds mesh files as they are (Collada materials kept);
            ``"compact"`` embeds coal's triangles as binary arrays (smaller, one colour).
        show_grid: Draw a grid sized to the scene just below it (meshcat's own is hidden).
        show_axes: Keep meshcat's world axes.
        background: Top and bottom colours of the background gradient (0-255 RGB).
    """

    force_scale: float | None = None
    robot_color: RGBA | None = None
    obstacle_color: RGBA = (0.86, 0.08, 0.08, 1.0)
    reference_color: RGBA = (0.3, 0.85, 0.0, 1.0)
    segment_color: RGBA = (1.0, 0.85, 0.0, 1.0)
    force_color: RGBA = (0.95, 0.0, 0.75, 1.0)
    reference_radius: float = 0.03
    segment_radius: float = 0.006
    arrow_radius: float = 0.012
    meshes: Literal["file", "compact"] = "file"
    show_grid: bool = True
    show_axes: bool = False
    background: tuple[tuple[int, int, int], tuple[int, int, int]] = field(
        default=((250, 250, 250), (190, 196, 204))
    )


def auto_force_scale(forces: ArrayLike, scene_size: float) -> float:
    """A round force scale that draws the largest force about 30 % of the scene's size.

    Args:
        forces: Forces, any shape (..., 3) [N].
        scene_size: Characteristic size of the scene (e.g. its bounding box diagonal) [m].

    Returns:
        A scale of the form {1, 2, 5} x 10^k [m/N]; 0.01 m/N when all forces are zero.
    """
    f = np.asarray(forces, dtype=float).reshape(-1, 3)
    fmax = float(np.max(np.linalg.norm(f, axis=1))) if f.size else 0.0
    if not math.isfinite(fmax) or fmax <= 0.0 or scene_size <= 0.0:
        return 0.01
    raw = 0.3 * scene_size / fmax
    k = math.floor(math.log10(raw))
    for m in (5.0, 2.0, 1.0):
        if m * 10.0**k <= raw:
            return m * 10.0**k
    return 10.0**k


def format_force_scale(scale: float) -> str:
    """Human-readable force scale, e.g. ``"0.01 m/N (10 cm = 10 N)"``."""
    if scale <= 0:
        return f"{scale:g} m/N"
    newtons_per_10cm = 0.1 / scale
    return f"{scale:g} m/N (10 cm = {newtons_per_10cm:.3g} N)"


# --------------------------------------------------------------------------------------------
# Low-level meshcat commands (plain dicts, lowered as meshcat.commands would)
# --------------------------------------------------------------------------------------------


class _Sink(Protocol):
    def send(self, cmd: dict[str, Any]) -> None: ...


class _Lowered:
    """Adapter: an already lowered command, for ``meshcat``'s ``ViewerWindow.send``."""

    __slots__ = ("cmd",)

    def __init__(self, cmd: dict[str, Any]) -> None:
        self.cmd = cmd

    def lower(self) -> dict[str, Any]:
        return self.cmd


class _RecordingSink:
    """Keeps the commands (for a static page)."""

    def __init__(self) -> None:
        self.commands: list[dict[str, Any]] = []

    def send(self, cmd: dict[str, Any]) -> None:
        self.commands.append(cmd)


class _WindowSink:
    """Sends the commands to a meshcat server through a ``ViewerWindow``."""

    def __init__(self, window: Any) -> None:
        self.window = window

    def send(self, cmd: dict[str, Any]) -> None:
        try:
            self.window.send(_Lowered(cmd))
        except Exception as exc:  # zmq.Again on timeout, ZMQError on a dead server
            raise ViewerError(f"meshcat server did not answer: {exc!r}") from exc


def _import_meshcat() -> Any:
    """Import meshcat (slow; its server module warns about a pyzmq deprecation)."""
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", category=DeprecationWarning, module=r"meshcat(\..*)?")
        warnings.filterwarnings("ignore", message=r".*zmq\.eventloop\.ioloop.*")
        import meshcat
        import meshcat.animation
        import meshcat.path
    return meshcat


def _set_object(path: str, obj: dict[str, Any]) -> dict[str, Any]:
    return {"type": "set_object", "path": path, "object": obj}


def _set_transform(path: str, matrix: NDArray[np.float64]) -> dict[str, Any]:
    return {"type": "set_transform", "path": path, "matrix": _col_major(matrix)}


def _set_property(path: str, key: str, value: Any) -> dict[str, Any]:
    return {"type": "set_property", "path": path, "property": key, "value": value}


def _col_major(m: NDArray[np.float64]) -> list[float]:
    return [float(v) for v in np.asarray(m, dtype=float).T.reshape(-1)]


def _color_int(rgba: Sequence[float]) -> int:
    r, g, b = (min(255, max(0, round(float(c) * 255))) for c in rgba[:3])
    return int(r) * 65536 + int(g) * 256 + int(b)


class _Ids:
    """Deterministic uuids, so that the same data gives the same page."""

    def __init__(self) -> None:
        self.n = 0

    def __call__(self, kind: str) -> str:
        self.n += 1
        return f"vffnull-{kind}-{self.n:06d}"


def _material(ids: _Ids, rgba: Sequence[float], *, basic: bool = False) -> dict[str, Any]:
    alpha = float(rgba[3]) if len(rgba) > 3 else 1.0
    return {
        "uuid": ids("mat"),
        "type": "MeshBasicMaterial" if basic else "MeshPhongMaterial",
        "color": _color_int(rgba),
        "reflectivity": 0.5,
        "side": 2,
        "transparent": alpha < 1.0,
        "opacity": alpha,
        "linewidth": 1.0,
        "wireframe": False,
        "wireframeLinewidth": 1.0,
        "vertexColors": 0,
    }


def _mesh_object(
    ids: _Ids,
    geometry: dict[str, Any],
    material: dict[str, Any],
    matrix: NDArray[np.float64] | None = None,
) -> dict[str, Any]:
    """A three.js JSON object holding one mesh; ``matrix`` is its intrinsic 4x4 transform."""
    m = np.eye(4) if matrix is None else matrix
    return {
        "metadata": {"version": 4.5, "type": "Object"},
        "geometries": [geometry],
        "materials": [material],
        "object": {
            "uuid": ids("obj"),
            "type": "Mesh",
            "geometry": geometry["uuid"],
            "material": material["uuid"],
            "matrix": _col_major(m),
        },
    }


# three.js cylinders run along y; ours along z.
_Y_TO_Z = np.array([[1.0, 0, 0, 0], [0, 0, -1.0, 0], [0, 1.0, 0, 0], [0, 0, 0, 1.0]])


def _sphere_geom(ids: _Ids, r: float) -> dict[str, Any]:
    return {
        "uuid": ids("geom"),
        "type": "SphereGeometry",
        "radius": float(r),
        "widthSegments": 24,
        "heightSegments": 16,
    }


def _box_geom(ids: _Ids, size: ArrayLike) -> dict[str, Any]:
    size = np.asarray(size, dtype=float).reshape(3)
    return {
        "uuid": ids("geom"),
        "type": "BoxGeometry",
        "width": float(size[0]),
        "height": float(size[1]),
        "depth": float(size[2]),
    }


def _cylinder_geom(
    ids: _Ids, height: float, r_top: float, r_bottom: float, segments: int = 32
) -> dict[str, Any]:
    return {
        "uuid": ids("geom"),
        "type": "CylinderGeometry",
        "radiusTop": float(r_top),
        "radiusBottom": float(r_bottom),
        "height": float(height),
        "radialSegments": int(segments),
    }


def _packed(array: NDArray[Any]) -> Any:
    """A numpy array as meshcat packs it (msgpack Ext holding the raw little-endian bytes)."""
    import umsgpack

    codes = {np.dtype(np.float32): 0x17, np.dtype(np.uint32): 0x16, np.dtype(np.uint16): 0x14}
    a = np.ascontiguousarray(array)
    return {
        "itemSize": int(a.shape[0]) if a.ndim == 2 else 1,
        "type": {0x17: "Float32Array", 0x16: "Uint32Array", 0x14: "Uint16Array"}[codes[a.dtype]],
        "array": umsgpack.Ext(codes[a.dtype], a.T.astype(a.dtype.newbyteorder("<")).tobytes()),
        "normalized": False,
    }


def _buffer_geom(ids: _Ids, vertices: ArrayLike, faces: ArrayLike) -> dict[str, Any]:
    """A triangle mesh as a three.js BufferGeometry (normals computed by the viewer)."""
    v = np.asarray(vertices, dtype=np.float32).reshape(-1, 3)
    f = np.asarray(faces).reshape(-1, 3)
    f = f.astype(np.uint16 if v.shape[0] < 65536 else np.uint32)
    return {
        "uuid": ids("geom"),
        "type": "BufferGeometry",
        "data": {"attributes": {"position": _packed(v.T)}, "index": _packed(f.reshape(1, -1))},
    }


def capsule_mesh(
    radius: float, length: float, *, segments: int = 32, rings: int = 8
) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """Triangles of a capsule along z, centred at the origin.

    Args:
        radius: Radius of the caps and of the straight part [m].
        length: Length of the straight part between the caps' centres [m].
        segments: Number of divisions around the axis.
        rings: Number of latitude divisions of each hemispherical cap.

    Returns:
        ``(vertices (V, 3) [m], faces (F, 3) vertex indices)``, counter-clockwise from outside.
    """
    h = 0.5 * float(length)
    lats = []  # (z offset, polar angle) rows from the top pole to the bottom pole
    for i in range(rings + 1):
        lats.append((h, 0.5 * math.pi * i / rings))
    for i in range(rings + 1):
        lats.append((-h, 0.5 * math.pi + 0.5 * math.pi * i / rings))
    phis = np.linspace(0.0, 2.0 * math.pi, segments, endpoint=False)
    verts = []
    for z0, theta in lats:
        s, c = math.sin(theta), math.cos(theta)
        for phi in phis:
            verts.append((radius * s * math.cos(phi), radius * s * math.sin(phi), z0 + radius * c))
    faces = []
    n_rows = len(lats)
    for i in range(n_rows - 1):
        for j in range(segments):
            a = i * segments + j
            b = i * segments + (j + 1) % segments
            c_ = (i + 1) * segments + j
            d = (i + 1) * segments + (j + 1) % segments
            faces.append((a, c_, b))
            faces.append((b, c_, d))
    return np.asarray(verts, dtype=float), np.asarray(faces, dtype=np.int64)


# --------------------------------------------------------------------------------------------
# Scene: robot, obstacles, reference, field overlays
# --------------------------------------------------------------------------------------------


def _safe(name: str) -> str:
    return "".join(ch if ch.isalnum() or ch in "-_." else "_" for ch in name) or "_"


def _rot_y_to(d: NDArray[np.float64]) -> NDArray[np.float64]:
    """Rotation matrices taking +y to the unit vectors ``d`` (shape (..., 3) -> (..., 3, 3))."""
    d = np.asarray(d, dtype=float)
    shape = d.shape[:-1]
    d = d.reshape(-1, 3)
    y = np.array([0.0, 1.0, 0.0])
    out = np.empty((d.shape[0], 3, 3))
    for i, di in enumerate(d):
        v = np.cross(y, di)
        c = float(np.dot(y, di))
        if c < -1.0 + 1e-9:
            out[i] = np.diag([1.0, -1.0, -1.0])  # half turn about x
            continue
        vx = np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])
        out[i] = np.eye(3) + vx + vx @ vx / (1.0 + c)
    return out.reshape(*shape, 3, 3)


def _quat_xyzw(rot: NDArray[np.float64]) -> NDArray[np.float64]:
    """Quaternions (x, y, z, w) of rotation matrices, shape (..., 3, 3) -> (..., 4)."""
    r = np.asarray(rot, dtype=float)
    shape = r.shape[:-2]
    r = r.reshape(-1, 3, 3)
    out = np.empty((r.shape[0], 4))
    for i, ri in enumerate(r):
        tr = ri[0, 0] + ri[1, 1] + ri[2, 2]
        if tr > 0:
            s = 2.0 * math.sqrt(tr + 1.0)
            out[i] = [
                (ri[2, 1] - ri[1, 2]) / s,
                (ri[0, 2] - ri[2, 0]) / s,
                (ri[1, 0] - ri[0, 1]) / s,
                0.25 * s,
            ]
        elif ri[0, 0] > ri[1, 1] and ri[0, 0] > ri[2, 2]:
            s = 2.0 * math.sqrt(1.0 + ri[0, 0] - ri[1, 1] - ri[2, 2])
            out[i] = [
                0.25 * s,
                (ri[0, 1] + ri[1, 0]) / s,
                (ri[0, 2] + ri[2, 0]) / s,
                (ri[2, 1] - ri[1, 2]) / s,
            ]
        elif ri[1, 1] > ri[2, 2]:
            s = 2.0 * math.sqrt(1.0 + ri[1, 1] - ri[0, 0] - ri[2, 2])
            out[i] = [
                (ri[0, 1] + ri[1, 0]) / s,
                0.25 * s,
                (ri[1, 2] + ri[2, 1]) / s,
                (ri[0, 2] - ri[2, 0]) / s,
            ]
        else:
            s = 2.0 * math.sqrt(1.0 + ri[2, 2] - ri[0, 0] - ri[1, 1])
            out[i] = [
                (ri[0, 2] + ri[2, 0]) / s,
                (ri[1, 2] + ri[2, 1]) / s,
                0.25 * s,
                (ri[1, 0] - ri[0, 1]) / s,
            ]
        out[i] /= np.linalg.norm(out[i])
    return out.reshape(*shape, 4)


@dataclass(frozen=True, eq=False)
class _PairPose:
    """Node poses of one pair's segment, arrow shaft and arrow head (each (pos, quat, scale))."""

    seg: tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]
    shaft: tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]
    head: tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]
    has_force: NDArray[np.bool_]


_HEAD_LENGTH_FACTOR = 4.0  # head length / arrow radius
_HEAD_RADIUS_FACTOR = 2.2  # head radius / arrow radius
_TINY = 1e-9


def _pair_poses(
    wl: NDArray[np.float64],
    wo: NDArray[np.float64],
    force: NDArray[np.float64],
    force_scale: float,
    arrow_radius: float,
) -> _PairPose:
    """Poses for arrays of pairs (..., 3): unit objects along +y, scaled to length."""
    seg_vec = wo - wl
    seg_len = np.linalg.norm(seg_vec, axis=-1)
    seg_dir = np.where(
        seg_len[..., None] > _TINY, seg_vec / np.maximum(seg_len, _TINY)[..., None], [0, 1, 0]
    )
    seg_q = _quat_xyzw(_rot_y_to(seg_dir))
    ones = np.ones_like(seg_len)
    seg_scale = np.stack([ones, np.maximum(seg_len, 1e-6), ones], axis=-1)

    arrow = force * force_scale
    a_len = np.linalg.norm(arrow, axis=-1)
    has = a_len > 1e-6
    a_dir = np.where(has[..., None], arrow / np.maximum(a_len, _TINY)[..., None], [0, 1, 0])
    a_q = _quat_xyzw(_rot_y_to(a_dir))
    head_len = _HEAD_LENGTH_FACTOR * arrow_radius
    # Short arrows: shrink the head with the arrow (head at most 40 % of the arrow).
    head_s = np.clip(0.4 * a_len / head_len, 1e-6, 1.0)
    shaft_len = np.maximum(a_len - head_s * head_len, 1e-6)
    shaft_scale = np.stack([ones, shaft_len, ones], axis=-1)
    head_pos = wl + a_dir * shaft_len[..., None]
    head_scale = np.stack([head_s, head_s, head_s], axis=-1)
    return _PairPose(
        seg=(wl, seg_q, seg_scale),
        shaft=(wl, a_q, shaft_scale),
        head=(head_pos, a_q, head_scale),
        has_force=has,
    )


def _trs(pos: ArrayLike, quat: ArrayLike, scale: ArrayLike) -> NDArray[np.float64]:
    """4x4 transform from translation, quaternion (x, y, z, w) and scale."""
    x, y, z, w = (float(v) for v in np.asarray(quat, dtype=float))
    r = np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )
    m = np.eye(4)
    m[:3, :3] = r * np.asarray(scale, dtype=float)[None, :]
    m[:3, 3] = np.asarray(pos, dtype=float)
    return m


def _translation(p: ArrayLike) -> NDArray[np.float64]:
    m = np.eye(4)
    m[:3, 3] = np.asarray(p, dtype=float).reshape(3)
    return m


def _nice_step(raw: float) -> float:
    """The smallest of {1, 2, 5} x 10^k at least ``raw`` (> 0)."""
    k = math.floor(math.log10(max(raw, 1e-9)))
    for m in (1.0, 2.0, 5.0, 10.0):
        if m * 10.0**k >= raw * (1 - 1e-9):
            return m * 10.0**k
    return 10.0 ** (k + 1)


def _segments_along(a: NDArray[np.float64], b: NDArray[np.float64], n: int) -> NDArray[np.float64]:
    """Endpoints (2n, 3) of ``n`` consecutive segments from ``a`` to ``b``."""
    s = np.linspace(0.0, 1.0, max(n, 1) + 1)
    pts = a[None, :] + (b - a)[None, :] * s[:, None]
    return np.repeat(pts, 2, axis=0)[1:-1]


class _Scene:
    """Builds and drives vffnull's objects in a meshcat scene (through a command sink)."""

    def __init__(self, style: ViewerStyle, prefix: str = ROOT_PATH) -> None:
        self.style = style
        self.prefix = prefix.rstrip("/")
        self.ids = _Ids()
        self.model: Any = None
        self.visual_model: Any = None
        self.data: Any = None
        self.geom_data: Any = None
        self.geom_paths: list[str | None] = []
        self.obstacle_paths: list[str] = []
        self.obstacles: tuple[ObstacleShape, ...] = ()
        self.pair_paths: list[str] = []
        self.force_scale = style.force_scale if style.force_scale is not None else 0.01

    # paths ---------------------------------------------------------------------------------
    @property
    def robot_path(self) -> str:
        return f"{self.prefix}/robot"

    @property
    def reference_path(self) -> str:
        return f"{self.prefix}/reference"

    def pair_path(self, i: int, names: Sequence[str] = ()) -> str:
        label = _safe(names[i]) if i < len(names) else f"pair{i:03d}"
        return f"{self.prefix}/field/{label}"

    # loading -------------------------------------------------------------------------------
    def settings_commands(
        self,
        bounds: tuple[NDArray[np.float64], NDArray[np.float64]] | None,
        shift: NDArray[np.float64] | None = None,
    ) -> list[dict[str, Any]]:
        """Background, axes, and a grid sized to ``bounds`` just below them.

        meshcat's own 20 m grid is hidden and replaced (when ``bounds`` are known) by one
        whose spacing suits the scene, made of cell-long segments (software renderers drop
        whole lines that cross the camera's near plane). ``shift`` is unused by the grid (it
        lives under the scene root and moves with it) and kept for symmetry.
        """
        del shift
        cmds = []
        top, bottom = self.style.background
        cmds.append(_set_property("/Background", "top_color", [c / 255.0 for c in top]))
        cmds.append(_set_property("/Background", "bottom_color", [c / 255.0 for c in bottom]))
        cmds.append(_set_property("/Axes", "visible", bool(self.style.show_axes)))
        cmds.append(_set_property("/Grid", "visible", False))
        if bounds is not None and self.style.show_grid:
            cmds.extend(self.grid_commands(bounds))
        return cmds

    def grid_commands(
        self, bounds: tuple[NDArray[np.float64], NDArray[np.float64]]
    ) -> list[dict[str, Any]]:
        """A horizontal grid under the scene: minor lines and the world x and y axes."""
        lo, hi = (np.asarray(b, dtype=float) for b in bounds)
        size = float(max(hi[0] - lo[0], hi[1] - lo[1], 0.2))
        step = _nice_step(size / 8.0)
        half = 0.75 * size + step
        cx = round(0.5 * (lo[0] + hi[0]) / step) * step
        cy = round(0.5 * (lo[1] + hi[1]) / step) * step
        n = math.ceil(half / step)
        xs = cx + step * np.arange(-n, n + 1)
        ys = cy + step * np.arange(-n, n + 1)
        z = min(0.0, float(lo[2])) - 2e-3
        minor: list[NDArray[np.float64]] = []
        axes: list[NDArray[np.float64]] = []
        for x in xs:
            segs = _segments_along(np.array([x, ys[0], z]), np.array([x, ys[-1], z]), len(ys) - 1)
            (axes if abs(x) < 1e-9 else minor).append(segs)
        for y in ys:
            segs = _segments_along(np.array([xs[0], y, z]), np.array([xs[-1], y, z]), len(xs) - 1)
            (axes if abs(y) < 1e-9 else minor).append(segs)
        cmds = []
        for name, parts, color, opacity in (
            ("minor", minor, (0.45, 0.47, 0.5, 1.0), 0.55),
            ("axes", axes, (0.15, 0.15, 0.18, 1.0), 0.9),
        ):
            path = f"{self.prefix}/grid/{name}"
            if not parts:
                cmds.append({"type": "delete", "path": path})
                continue
            pts = np.concatenate(parts).astype(np.float32)
            geom = {
                "uuid": self.ids("geom"),
                "type": "BufferGeometry",
                "data": {"attributes": {"position": _packed(pts.T)}},
            }
            mat = {
                "uuid": self.ids("mat"),
                "type": "LineBasicMaterial",
                "color": _color_int(color),
                "linewidth": 1.0,
                "transparent": True,
                "opacity": opacity,
                "depthWrite": False,
            }
            obj = _mesh_object(self.ids, geom, mat)
            obj["object"]["type"] = "LineSegments"
            cmds.append(_set_object(path, obj))
        return cmds

    def load_commands(
        self,
        model: Any,
        visual_model: Any,
        obstacles: Sequence[ObstacleShape],
        *,
        n_pairs: int = 0,
        pair_names: Sequence[str] = (),
        with_reference: bool = True,
        pairs: Sequence[int] | None = None,
    ) -> list[dict[str, Any]]:
        """set_object commands for the robot, the obstacles, the reference and the pairs."""
        import pinocchio as pin

        self.model = model
        self.visual_model = visual_model
        self.data = model.createData()
        self.geom_data = pin.GeometryData(visual_model)
        cmds: list[dict[str, Any]] = [{"type": "delete", "path": self.prefix}]
        self.geom_paths = []
        used: set[str] = set()
        for i, go in enumerate(visual_model.geometryObjects):
            name = _safe(go.name)
            while name in used:
                name += f"_{i}"
            used.add(name)
            path = f"{self.robot_path}/{name}"
            obj = self._geometry_object(go)
            if obj is None:
                self.geom_paths.append(None)
                continue
            self.geom_paths.append(path)
            cmds.append(_set_object(path, obj))
        self.obstacles = tuple(obstacles)
        self.obstacle_paths = []
        for ob in self.obstacles:
            path = f"{self.prefix}/obstacles/{_safe(ob.name)}"
            self.obstacle_paths.append(path)
            cmds.append(_set_object(path, self._obstacle_object(ob)))
        if with_reference:
            # A marker: drawn over everything (it usually sits inside the tip).
            mat = _material(self.ids, self.style.reference_color)
            mat["depthTest"] = False
            geom = _sphere_geom(self.ids, self.style.reference_radius)
            ref = _mesh_object(self.ids, geom, mat)
            ref["object"]["renderOrder"] = 10
            cmds.append(_set_object(self.reference_path, ref))
        self.pair_paths = []
        cmds.extend(self.add_pairs(n_pairs, pair_names, pairs))
        return cmds

    def add_pairs(
        self, n_pairs: int, names: Sequence[str] = (), only: Sequence[int] | None = None
    ) -> list[dict[str, Any]]:
        """Objects of pairs ``len(pair_paths) .. n_pairs - 1`` (hidden at first)."""
        cmds: list[dict[str, Any]] = []
        st = self.style
        r = st.arrow_radius
        head_len = _HEAD_LENGTH_FACTOR * r
        unit_up = _translation([0.0, 0.5, 0.0])
        head_up = _translation([0.0, 0.5 * head_len, 0.0])
        wanted = set(range(n_pairs)) if only is None else set(only)
        for i in range(len(self.pair_paths), n_pairs):
            path = self.pair_path(i, names)
            self.pair_paths.append(path)
            if i not in wanted:
                continue
            seg = _mesh_object(
                self.ids,
                _cylinder_geom(self.ids, 1.0, st.segment_radius, st.segment_radius, 12),
                _material(self.ids, st.segment_color),
                unit_up,
            )
            shaft = _mesh_object(
                self.ids,
                _cylinder_geom(self.ids, 1.0, r, r, 16),
                _material(self.ids, st.force_color),
                unit_up,
            )
            head = _mesh_object(
                self.ids,
                _cylinder_geom(self.ids, head_len, 0.0, _HEAD_RADIUS_FACTOR * r, 16),
                _material(self.ids, st.force_color),
                head_up,
            )
            cmds.append(_set_object(f"{path}/segment", seg))
            cmds.append(_set_object(f"{path}/shaft", shaft))
            cmds.append(_set_object(f"{path}/head", head))
            for part in ("segment", "shaft", "head"):
                cmds.append(_set_property(f"{path}/{part}", "visible", False))
        return cmds

    def _robot_material(self, go: Any) -> dict[str, Any]:
        rgba: Sequence[float] | None = self.style.robot_color
        if rgba is None:
            rgba = [float(c) for c in np.asarray(go.meshColor).reshape(-1)[:4]]
        return _material(self.ids, rgba)

    def _geometry_object(self, go: Any) -> dict[str, Any] | None:
        """three.js JSON of one pinocchio GeometryObject (None if unsupported)."""
        import coal

        geom = go.geometry
        ids = self.ids
        scale = np.diag([*np.asarray(go.meshScale, dtype=float).reshape(3), 1.0])
        mesh_path = str(getattr(go, "meshPath", "") or "")
        suffix = Path(mesh_path).suffix.lower()
        try:
            if isinstance(geom, coal.Sphere):
                g = _sphere_geom(ids, geom.radius)
                return _mesh_object(ids, g, self._robot_material(go))
            if isinstance(geom, coal.Box):
                g = _box_geom(ids, 2.0 * np.asarray(geom.halfSide))
                return _mesh_object(ids, g, self._robot_material(go))
            if isinstance(geom, coal.Cylinder):
                r = geom.radius
                g = _cylinder_geom(ids, 2.0 * geom.halfLength, r, r)
                return _mesh_object(ids, g, self._robot_material(go), _Y_TO_Z)
            if isinstance(geom, coal.Cone):
                g = _cylinder_geom(ids, 2.0 * geom.halfLength, 0.0, geom.radius)
                return _mesh_object(ids, g, self._robot_material(go), _Y_TO_Z)
            if isinstance(geom, coal.Capsule):
                v, f = capsule_mesh(geom.radius, 2.0 * geom.halfLength)
                return _mesh_object(ids, _buffer_geom(ids, v, f), self._robot_material(go))
            if self.style.meshes == "file" and suffix in (".dae", ".stl", ".obj"):
                return self._mesh_file_object(go, mesh_path, suffix, scale)
            if isinstance(geom, coal.BVHModelBase) and geom.num_vertices > 0:
                # coal's triangles already include the mesh scale.
                v = np.asarray(geom.vertices(), dtype=float).reshape(-1, 3)
                f = np.array([list(t) for t in _triangles(geom)], dtype=np.int64)
                return _mesh_object(ids, _buffer_geom(ids, v, f), self._robot_material(go))
            if suffix in (".dae", ".stl", ".obj"):
                return self._mesh_file_object(go, mesh_path, suffix, scale)
        except Exception as exc:  # a broken mesh must not stop the whole view
            warnings.warn(f"cannot draw geometry {go.name!r}: {exc}", stacklevel=3)
            return None
        warnings.warn(
            f"cannot draw geometry {go.name!r} of type {type(geom).__name__}", stacklevel=3
        )
        return None

    def _mesh_file_object(
        self, go: Any, mesh_path: str, suffix: str, scale: NDArray[np.float64]
    ) -> dict[str, Any]:
        import umsgpack

        ids = self.ids
        own_materials = (
            suffix == ".dae" and self.style.robot_color is None and not go.overrideMaterial
        )
        if own_materials:
            # Like pinocchio's meshcat viewer: the Collada file with its own materials.
            with open(mesh_path, encoding="utf-8", errors="replace") as fh:
                text = fh.read()
            return {
                "metadata": {"version": 4.5, "type": "Object"},
                "geometries": [],
                "materials": [],
                "object": {
                    "uuid": ids("obj"),
                    "type": "_meshfile_object",
                    "format": "dae",
                    "data": text,
                    "resources": {},
                    "matrix": _col_major(scale),
                },
            }
        data: Any
        if suffix == ".stl":
            with open(mesh_path, "rb") as fb:
                data = umsgpack.Ext(0x12, fb.read())
        else:
            with open(mesh_path, encoding="utf-8", errors="replace") as fh:
                data = fh.read()
        g = {"uuid": ids("geom"), "type": "_meshfile_geometry", "format": suffix[1:], "data": data}
        return _mesh_object(ids, g, self._robot_material(go), scale)

    def _obstacle_object(self, ob: ObstacleShape) -> dict[str, Any]:
        ids = self.ids
        mat = _material(ids, self.style.obstacle_color)
        if ob.shape == "sphere":
            return _mesh_object(ids, _sphere_geom(ids, float(ob.radius or 0.0)), mat)
        if ob.shape == "box":
            assert ob.size is not None
            return _mesh_object(ids, _box_geom(ids, ob.size), mat)
        r = float(ob.radius or 0.0)
        length = float(ob.length or 0.0)
        if ob.shape == "cylinder":
            g = _cylinder_geom(ids, max(length, 1e-4), r, r, 48)
            return _mesh_object(ids, g, mat, _Y_TO_Z)
        v, f = capsule_mesh(r, length)
        return _mesh_object(ids, _buffer_geom(ids, v, f), mat)

    # poses ---------------------------------------------------------------------------------
    def robot_placements(self, q: ArrayLike) -> list[NDArray[np.float64]]:
        """World 4x4 placements of the drawn geometries at configuration ``q``."""
        import pinocchio as pin

        qa = np.asarray(q, dtype=float).reshape(-1)
        if qa.shape[0] != self.model.nq:
            raise StateError(f"q must have {self.model.nq} entries, got {qa.shape[0]}")
        pin.forwardKinematics(self.model, self.data, qa)
        pin.updateGeometryPlacements(self.model, self.data, self.visual_model, self.geom_data)
        return [np.array(m.homogeneous) for m in self.geom_data.oMg]

    def frame_commands(
        self,
        q: ArrayLike,
        obstacle_positions: ArrayLike | None,
        reference: ArrayLike | None,
        overlays: OverlayFrame | None,
        visible_cache: dict[str, bool],
    ) -> list[dict[str, Any]]:
        """set_transform / visibility commands of one time step."""
        cmds = []
        for path, m in zip(self.geom_paths, self.robot_placements(q), strict=False):
            if path is not None:
                cmds.append(_set_transform(path, m))
        if obstacle_positions is not None and self.obstacle_paths:
            pos = np.asarray(obstacle_positions, dtype=float).reshape(-1, 3)
            if pos.shape[0] != len(self.obstacle_paths):
                raise StateError(
                    f"expected {len(self.obstacle_paths)} obstacle positions, got {pos.shape[0]}"
                )
            for path, p in zip(self.obstacle_paths, pos, strict=False):
                cmds.append(_set_transform(path, _translation(p)))
        if reference is not None:
            cmds.append(_set_transform(self.reference_path, _translation(reference)))
        if overlays is not None:
            if overlays.n_pairs > len(self.pair_paths):
                cmds.extend(self.add_pairs(overlays.n_pairs))
            poses = _pair_poses(
                overlays.witness_link,
                overlays.witness_obstacle,
                overlays.force,
                self.force_scale,
                self.style.arrow_radius,
            )
            for i in range(overlays.n_pairs):
                path = self.pair_paths[i]
                act = bool(overlays.active[i])
                parts = {
                    "segment": (act, poses.seg),
                    "shaft": (act and bool(poses.has_force[i]), poses.shaft),
                    "head": (act and bool(poses.has_force[i]), poses.head),
                }
                for part, (vis, pose) in parts.items():
                    node = f"{path}/{part}"
                    if vis:
                        m = _trs(pose[0][i], pose[1][i], pose[2][i])
                        cmds.append(_set_transform(node, m))
                    if visible_cache.get(node) is not vis:
                        cmds.append(_set_property(node, "visible", vis))
                        visible_cache[node] = vis
        return cmds

    # camera --------------------------------------------------------------------------------
    def camera_commands(
        self, view: CameraView, *, shift_root: bool
    ) -> tuple[list[dict[str, Any]], NDArray[np.float64]]:
        """Place meshcat's default camera.

        meshcat's orbit controls always look at (and orbit around) the world origin unless
        the page moves their target (the replay page does). With ``shift_root`` the whole
        vffnull scene is translated by ``-view.target`` instead, so that a plain meshcat page
        (live viewer, :func:`show`) looks at the scene's centre.

        Returns:
            The commands and the translation applied to the scene root [m].
        """
        if shift_root:
            shift = -np.asarray(view.target, dtype=float)
            pos = np.asarray(view.position, dtype=float) + shift
            cmds = [_set_transform(self.prefix, _translation(shift))]
        else:
            shift = np.zeros(3)
            pos = np.asarray(view.position, dtype=float)
            cmds = []
        cam = "/Cameras/default/rotated/<object>"
        # With /Cameras/default at the identity, the camera's parent frame is three.js's
        # (y-up) world: meshcat's (x, y, z) is three.js's (x, z, -y).
        cmds += [
            _set_transform("/Cameras/default", np.eye(4)),
            _set_property(cam, "position", [float(pos[0]), float(pos[2]), float(-pos[1])]),
            _set_property(cam, "fov", float(view.fov)),
            _set_property(cam, "near", float(view.near)),
            _set_property(cam, "far", float(view.far)),
            _set_property(cam, "zoom", 1.0),
        ]
        return cmds, shift

    # animation -----------------------------------------------------------------------------
    def animation_command(
        self, data: ReplayData, fps: float, *, pairs: Sequence[int], repetitions: float
    ) -> tuple[dict[str, Any], float]:
        """The set_animation command playing the whole run; returns it and its duration [s]."""
        _import_meshcat()
        from meshcat.animation import AnimationClip, AnimationTrack

        idx, frames = sample_frames(data.t, fps)
        clips: list[tuple[str, Any]] = []

        def clip_for(path: str, tracks: list[Any]) -> None:
            clip = AnimationClip(fps=float(fps))
            for tr in tracks:
                clip.tracks[tr.name] = tr
            clips.append((path, clip))

        def track(name: str, jstype: str, values: NDArray[np.float64]) -> Any:
            vals = np.asarray(values, dtype=float)
            if vals.shape[0] > 2 and np.allclose(vals, vals[0], rtol=0.0, atol=1e-7):
                keep = [0, len(frames) - 1]
            else:
                keep = list(range(len(frames)))
            return AnimationTrack(
                name, jstype, [float(frames[k]) for k in keep], [vals[k].tolist() for k in keep]
            )

        # Robot.
        placements = np.array([self.robot_placements(data.q[k]) for k in idx])  # (K, G, 4, 4)
        for g, path in enumerate(self.geom_paths):
            if path is None:
                continue
            m = placements[:, g]
            pos = m[:, :3, 3]
            quat = _quat_xyzw(m[:, :3, :3])
            _continuous_quats(quat)
            clip_for(
                path, [track("position", "vector3", pos), track("quaternion", "quaternion", quat)]
            )
        # Obstacles and reference.
        for ob, path in zip(data.obstacles, self.obstacle_paths, strict=False):
            clip_for(path, [track("position", "vector3", ob.positions[idx])])
        if data.reference is not None:
            clip_for(self.reference_path, [track("position", "vector3", data.reference[idx])])
        # Field overlays.
        ov = data.overlays
        if ov is not None:
            for i in pairs:
                act = ov.active[idx, i]
                poses = _pair_poses(
                    ov.witness_link[idx, i],
                    ov.witness_obstacle[idx, i],
                    ov.force[idx, i],
                    self.force_scale,
                    self.style.arrow_radius,
                )
                path = self.pair_paths[i]
                for part, vis, pose in (
                    ("segment", act, poses.seg),
                    ("shaft", act & poses.has_force, poses.shaft),
                    ("head", act & poses.has_force, poses.head),
                ):
                    if not np.any(vis):
                        continue
                    clip_for(f"{path}/{part}", _overlay_tracks(frames, vis, pose))
        from meshcat.path import Path as MeshcatPath

        lowered = []
        for path, clip in clips:
            mp = MeshcatPath(tuple(p for p in path.split("/") if p))
            lowered.append({"path": mp.lower(), "clip": clip.lower()})
        cmd = {
            "type": "set_animation",
            "animations": lowered,
            "options": {"play": True, "repetitions": repetitions},
            "path": "",
        }
        return cmd, float(frames[-1] / fps)


def _triangles(geom: Any) -> Iterator[tuple[int, int, int]]:
    """Vertex indices of a coal BVH model's triangles."""
    for k in range(geom.num_tris):
        tri = geom.tri_indices(k)
        yield int(tri[0]), int(tri[1]), int(tri[2])


def _continuous_quats(quat: NDArray[np.float64]) -> None:
    """Flip signs in place so that consecutive quaternions are in the same hemisphere."""
    for k in range(1, quat.shape[0]):
        if float(np.dot(quat[k], quat[k - 1])) < 0.0:
            quat[k] = -quat[k]


def _overlay_tracks(
    frames: NDArray[np.float64],
    vis: NDArray[np.bool_],
    pose: tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]],
) -> list[Any]:
    """Tracks of one overlay object: keys while visible (and one after, to hold) + visibility."""
    _import_meshcat()
    from meshcat.animation import AnimationTrack

    n = len(frames)
    keep = np.zeros(n, dtype=bool)
    keep[vis] = True
    keep[1:] |= vis[:-1]  # hold the pose on the frame it disappears
    keep[0] = keep[-1] = True
    first_vis = int(np.flatnonzero(vis)[0])
    ks = np.flatnonzero(keep)
    pos, quat, scale = (np.array(p, dtype=float) for p in pose)
    # Before it first appears, sit where it will appear (no interpolation from nowhere).
    pos[:first_vis] = pos[first_vis]
    quat[:first_vis] = quat[first_vis]
    scale[:first_vis] = scale[first_vis]
    _continuous_quats(quat)
    times = [float(frames[k]) for k in ks]
    tracks = [
        AnimationTrack("position", "vector3", times, [pos[k].tolist() for k in ks]),
        AnimationTrack("quaternion", "quaternion", times, [quat[k].tolist() for k in ks]),
        AnimationTrack("scale", "vector3", times, [scale[k].tolist() for k in ks]),
    ]
    changes = [0, *(int(k) for k in np.flatnonzero(vis[1:] != vis[:-1]) + 1)]
    vt = [float(frames[k]) for k in changes]
    vv = [bool(vis[k]) for k in changes]
    if changes[-1] != n - 1:
        vt.append(float(frames[-1]))
        vv.append(bool(vis[-1]))
    tracks.append(AnimationTrack("visible", "boolean", vt, vv))
    return tracks


def sample_frames(t: ArrayLike, fps: float) -> tuple[NDArray[np.intp], NDArray[np.float64]]:
    """Subsample a run at a frame rate.

    Args:
        t: Sample times, non-decreasing, shape (T,) [s].
        fps: Frames per second of the animation [1/s].

    Returns:
        ``(idx, frames)``: for each animation frame, the index of the latest sample at or
        before its time, and the frame's time in frame units ``(time - t[0]) * fps``. The last
        frame is at the end of the run.
    """
    ta = np.asarray(t, dtype=float)
    if not fps > 0:
        raise StateError(f"fps must be > 0, got {fps}")
    dur = float(ta[-1] - ta[0])
    n = math.floor(dur * fps + 1e-9)
    frames = np.arange(n + 1, dtype=float)
    if dur * fps - n > 1e-6:
        frames = np.append(frames, dur * fps)
    times = ta[0] + frames / fps
    idx = np.searchsorted(ta, times + 1e-9, side="right") - 1
    idx = np.clip(idx, 0, len(ta) - 1)
    if len(frames) == 1:  # a single sample: still give the clip a (short) duration
        frames = np.array([0.0, 1.0])
        idx = np.array([idx[0], idx[0]])
    return idx.astype(np.intp), frames


# --------------------------------------------------------------------------------------------
# Framing
# --------------------------------------------------------------------------------------------


def _geometry_aabbs(visual_model: Any) -> list[NDArray[np.float64]]:
    """Local AABB corners (8, 3) of each geometry object, in its own frame [m]."""
    out = []
    for go in visual_model.geometryObjects:
        g = go.geometry
        try:
            g.computeLocalAABB()
            lo = np.asarray(g.aabb_local.min_, dtype=float)
            hi = np.asarray(g.aabb_local.max_, dtype=float)
            if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
                raise ValueError
        except Exception:
            lo, hi = np.full(3, -0.05), np.full(3, 0.05)
        sel = np.array([[i >> 2 & 1, i >> 1 & 1, i & 1] for i in range(8)], dtype=bool)
        out.append(np.where(sel, hi, lo))
    return out


def _scene_camera(
    scene: _Scene,
    qs: ArrayLike,
    obstacles: Sequence[tuple[ObstacleShape, NDArray[np.float64]]],
    reference: ArrayLike | None,
) -> tuple[CameraView, tuple[NDArray[np.float64], NDArray[np.float64]]]:
    """Camera framing the robot at configurations ``qs``, the obstacles and the reference.

    Args:
        scene: A loaded scene (its model and visual model are used).
        qs: Configurations, shape (K, nq).
        obstacles: Each obstacle with its positions, shape (K', 3) [m].
        reference: Reference points, shape (K'', 3) [m], or None.

    Returns:
        The camera view and the bounding box ``(lo, hi)`` it frames [m].
    """
    corners = _geometry_aabbs(scene.visual_model)
    surface: list[NDArray[np.float64]] = []
    tracks: list[NDArray[np.float64]] = []  # (K, N, 3) point tracks: geometries, joints
    geo, joints = [], []
    for q in np.asarray(qs, dtype=float).reshape(-1, scene.model.nq):
        placements = scene.robot_placements(q)
        for m, c in zip(placements, corners, strict=False):
            surface.append(c @ m[:3, :3].T + m[:3, 3])
        geo.append([m[:3, 3] for m in placements])
        joints.append([np.asarray(p.translation, dtype=float) for p in scene.data.oMi])
    if geo:
        tracks.append(np.asarray(geo, dtype=float))
        tracks.append(np.asarray(joints, dtype=float))
    for ob, pos in obstacles:
        p = np.asarray(pos, dtype=float).reshape(-1, 3)
        he = ob.half_extent()
        surface.append(p - he)
        surface.append(p + he)
        tracks.append(p[:, None, :])
    if reference is not None:
        r = np.asarray(reference, dtype=float).reshape(-1, 3)
        surface.append(r)
        tracks.append(r[:, None, :])
    pts = np.concatenate(surface) if surface else np.zeros((1, 3))
    lo, hi = bounding_box(pts)
    normal = detect_plane(_moving_points(tracks)) if tracks else None
    return frame_scene(lo, hi, plane_normal=normal), (lo, hi)


def _moving_points(tracks: Sequence[NDArray[np.float64]], tol: float = 1e-6) -> NDArray[np.float64]:
    """The points of the tracks (K, N, 3) that move; all of them if none moves.

    A scene is planar when everything that *moves* stays in one plane: a static base below
    the plane, or a fixed obstacle beside it, does not count.
    """
    moving, every = [], []
    for tr in tracks:
        a = np.asarray(tr, dtype=float)
        pts = a.reshape(-1, 3)
        every.append(pts)
        span = np.max(np.ptp(a, axis=0), axis=-1) if a.shape[0] > 1 else np.zeros(a.shape[1])
        sel = span > tol
        if np.any(sel):
            moving.append(a[:, sel, :].reshape(-1, 3))
    return np.concatenate(moving if moving else every)


def _subsample(n: int, k: int) -> NDArray[np.intp]:
    """At most ``k`` indices spread over ``range(n)``, first and last included."""
    if n <= k:
        return np.arange(n, dtype=np.intp)
    return np.unique(np.linspace(0, n - 1, k).round().astype(np.intp))


def _replay_scene(
    data: ReplayData,
    style: ViewerStyle,
    fps: float,
    *,
    prefix: str = ROOT_PATH,
    loop: bool = True,
    shift_root: bool = False,
) -> tuple[_Scene, list[dict[str, Any]], dict[str, Any]]:
    """All the commands showing a replay, and facts about it for the page."""
    scene = _Scene(style, prefix)
    ov = data.overlays
    pairs: list[int] = []
    pair_names: tuple[str, ...] = ()
    if ov is not None:
        pairs = [int(i) for i in np.flatnonzero(np.any(ov.active, axis=0))]
        pair_names = ov.pair_names
    cmds = scene.load_commands(
        data.model,
        data.visual_model,
        data.obstacles,
        n_pairs=0 if ov is None else ov.n_pairs,
        pair_names=pair_names,
        with_reference=data.reference is not None,
        pairs=pairs,
    )
    sel = _subsample(len(data.t), 60)
    view, bounds = _scene_camera(
        scene,
        data.q[sel],
        [(o, o.positions) for o in data.obstacles],
        data.reference,
    )
    if style.force_scale is None:
        size = float(np.linalg.norm(bounds[1] - bounds[0]))
        forces = ov.force[ov.active] if ov is not None else np.zeros((0, 3))
        scene.force_scale = auto_force_scale(forces, size)
    cam_cmds, shift = scene.camera_commands(view, shift_root=shift_root)
    cmds.extend(scene.settings_commands(bounds, shift))
    cmds.extend(cam_cmds)
    # Initial pose (shown before the animation starts, and if it cannot run).
    cmds.extend(
        scene.frame_commands(
            data.q[0],
            np.array([o.positions[0] for o in data.obstacles]).reshape(-1, 3),
            None if data.reference is None else data.reference[0],
            None,
            {},
        )
    )
    anim, duration = scene.animation_command(
        data, fps, pairs=pairs, repetitions=math.inf if loop else 1
    )
    cmds.append(anim)
    info = {
        "title": data.title,
        "duration": duration,
        "t0": float(data.t[0]),
        "fps": float(fps),
        "force_scale": scene.force_scale,
        "force_scale_text": format_force_scale(scene.force_scale),
        "planar": bool(view.planar),
        "camera_position": [float(v) for v in view.position],
        "camera_target": [float(v) for v in view.target],
        "camera_fov": float(view.fov),
        "bounds": [[float(v) for v in bounds[0]], [float(v) for v in bounds[1]]],
        "obstacles": [o.name for o in data.obstacles],
        "n_pairs_drawn": len(pairs),
        "colors": {
            "robot": _hex(style.robot_color),
            "obstacle": _hex(style.obstacle_color),
            "reference": _hex(style.reference_color),
            "segment": _hex(style.segment_color),
            "force": _hex(style.force_color),
        },
    }
    return scene, cmds, info


def _hex(rgba: Sequence[float] | None) -> str | None:
    return None if rgba is None else f"#{_color_int(rgba):06x}"


# --------------------------------------------------------------------------------------------
# Notebook-friendly API
# --------------------------------------------------------------------------------------------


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


_SHARED_LIVE: list[LiveViewer] = []


def show(
    data: Any,
    viewer: Any = None,
    *,
    fps: float = 30.0,
    style: ViewerStyle | None = None,
    loop: bool = True,
) -> Any:
    """Show a run, animated, in a meshcat viewer (e.g. from a notebook).

    Args:
        data: A :class:`ReplayData`, or an object with a ``to_replay_data()`` method or a
            ``replay_data`` attribute (e.g. a simulation result).
        viewer: An existing ``meshcat.Visualizer`` (its path is used as the scene's root
            parent) or a :class:`LiveViewer`; None starts (once per process) a loopback-only
            :class:`LiveViewer`, closed when the interpreter exits.
        fps: Frame rate of the animation [1/s].
        style: Colours and sizes; None for the defaults.
        loop: Loop the animation forever (else play once).

    Returns:
        The ``meshcat.Visualizer`` showing the run (in Jupyter, ``.jupyter_cell()`` embeds it;
        ``.url()`` gives its address). For a page that needs no server, use
        :func:`save_replay` or :func:`vffnull.replay.replay_html`.
    """
    rd = _as_replay_data(data)
    st = style or ViewerStyle()
    if viewer is None:
        if not _SHARED_LIVE or not _SHARED_LIVE[0].running:
            _SHARED_LIVE[:] = [LiveViewer(quiet=False).start()]
        viewer = _SHARED_LIVE[0]
    if isinstance(viewer, LiveViewer):
        if not viewer.running:
            viewer.start()
        vis = viewer.visualizer
    else:
        vis = viewer
    prefix = vis.path.lower().rstrip("/") + "/vffnull"
    _, cmds, _ = _replay_scene(rd, st, fps, prefix=prefix, loop=loop, shift_root=True)
    sink = _WindowSink(vis.window)
    for c in cmds:
        sink.send(c)
    return vis


def save_replay(
    path: str | os.PathLike[str],
    data: Any,
    *,
    fps: float = 30.0,
    style: ViewerStyle | None = None,
    loop: bool = True,
    compress: bool = True,
) -> Path:
    """Write a self-contained HTML page that plays the run.

    Same as :func:`vffnull.replay.save_replay` (see there for the arguments).
    """
    from vffnull.replay import save_replay as _save

    return _save(path, data, fps=fps, style=style, loop=loop, compress=compress)


# --------------------------------------------------------------------------------------------
# Live viewer
# --------------------------------------------------------------------------------------------


_SERVER_CODE = "from vffnull.viewer import _serve_main; _serve_main()"


def _serve_main(argv: Sequence[str] | None = None) -> None:
    """Entry point of the meshcat server subprocess, bound to 127.0.0.1 only.

    meshcat's own ``meshcat-server`` binds its web server on every interface; this one wraps
    the same ZMQ/websocket bridge but listens on the loopback address, scans for free ports
    from the given ones, prints ``zmq_url=`` and ``web_url=`` lines, and exits when its parent
    process dies.
    """
    import argparse

    parser = argparse.ArgumentParser(prog="vffnull-meshcat-server")
    parser.add_argument("--zmq-port", type=int, default=6000)
    parser.add_argument("--web-port", type=int, default=7000)
    parser.add_argument("--parent-pid", type=int, default=0)
    args = parser.parse_args(argv)

    import tornado.ioloop

    _import_meshcat()
    from meshcat.servers import zmqserver

    zmqserver.DEFAULT_ZMQ_PORT = args.zmq_port
    zmqserver.DEFAULT_FILESERVER_PORT = args.web_port

    class _LoopbackBridge(zmqserver.ZMQWebSocketBridge):
        def make_app(self) -> Any:
            app = super().make_app()
            listen = app.listen

            def listen_loopback(port: int, **kwargs: Any) -> Any:
                kwargs.setdefault("address", "127.0.0.1")
                return listen(port, **kwargs)

            app.listen = listen_loopback
            return app

    bridge = _LoopbackBridge(host="127.0.0.1")
    sys.stdout.write(f"zmq_url={bridge.zmq_url}\nweb_url={bridge.web_url}\n")
    sys.stdout.flush()
    # Nothing else goes to the pipe our parent reads (it stops reading after the URLs).
    os.dup2(2, 1)
    sys.stdout = sys.stderr

    parent = args.parent_pid

    def check_parent() -> None:
        if parent and os.getppid() != parent:
            tornado.ioloop.IOLoop.current().stop()

    tornado.ioloop.PeriodicCallback(check_parent, 500).start()
    with contextlib.suppress(KeyboardInterrupt):
        bridge.run()


class LiveViewer:
    """A meshcat viewer fed step by step while a simulation runs.

    Starts its own meshcat server subprocess bound to 127.0.0.1 (free ports are scanned from
    ``zmq_port`` and ``web_port``), prints the page's URL, and stops the server (its whole
    process group) on :meth:`close`, on leaving a ``with`` block however it is left, at
    interpreter exit, and by itself within a second if this process dies.

    Example::

        with LiveViewer() as lv:
            lv.load(model, visual_model, obstacles)
            for k in range(len(t)):  # the simulation loop
                ...
                if lv.due(t[k]):  # 30 draws per simulated second, in real time
                    lv.tick(t[k], q[k], obstacle_positions[k], reference[k], overlays_k)

    Args:
        zmq_port: First port tried for the ZMQ command socket.
        web_port: First port tried for the web page.
        style: Colours and sizes; None for the defaults (force scale 0.01 m/N if unset).
        quiet: Do not print the URL.
        startup_timeout: Time allowed for the server to start [s].
        reply_timeout: Time allowed for the server to acknowledge one command [s].
    """

    def __init__(
        self,
        *,
        zmq_port: int = 6000,
        web_port: int = 7000,
        style: ViewerStyle | None = None,
        quiet: bool = False,
        startup_timeout: float = 30.0,
        reply_timeout: float = 10.0,
    ) -> None:
        self.zmq_port = int(zmq_port)
        self.web_port = int(web_port)
        self.style = style or ViewerStyle()
        self.quiet = quiet
        self.startup_timeout = float(startup_timeout)
        self.reply_timeout = float(reply_timeout)
        self.process: subprocess.Popen[bytes] | None = None
        self._log: Any = None
        self._vis: Any = None
        self._url = ""
        self._zmq_url = ""
        self._scene: _Scene | None = None
        self._visible: dict[str, bool] = {}
        self._framed = False
        self._camera: CameraView | Literal["auto"] | None = "auto"
        self._atexit: Callable[[], None] | None = None
        self._pace: tuple[float, float] | None = None  # (sim time, wall time) at the first tick
        self._last_tick: float | None = None

    # lifecycle -----------------------------------------------------------------------------
    @property
    def running(self) -> bool:
        """Whether the server subprocess is alive."""
        return self.process is not None and self.process.poll() is None

    @property
    def url(self) -> str:
        """The web page's URL (``http://127.0.0.1:<port>/static/``)."""
        return self._url

    @property
    def zmq_url(self) -> str:
        """The server's ZMQ command URL."""
        return self._zmq_url

    @property
    def visualizer(self) -> Any:
        """The ``meshcat.Visualizer`` connected to the server."""
        if self._vis is None:
            raise ViewerError("the live viewer is not started")
        return self._vis

    def start(self) -> LiveViewer:
        """Start the server and connect to it (no-op if running). Returns ``self``."""
        if self.running:
            return self
        self._log = tempfile.TemporaryFile()  # noqa: SIM115 (closed in close())
        env = dict(os.environ)
        src = str(Path(__file__).resolve().parents[2])
        env["PYTHONPATH"] = src + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
        cmd = [
            sys.executable,
            "-u",
            "-c",
            _SERVER_CODE,
            "--zmq-port",
            str(self.zmq_port),
            "--web-port",
            str(self.web_port),
            "--parent-pid",
            str(os.getpid()),
        ]
        self.process = subprocess.Popen(
            cmd,
            stdin=subprocess.DEVNULL,
            stdout=subprocess.PIPE,
            stderr=self._log,
            env=env,
            start_new_session=True,
        )
        self._atexit = self.close
        atexit.register(self._atexit)
        try:
            lines = self._read_urls()
            self._zmq_url = lines["zmq_url"]
            self._url = lines["web_url"]
            self._connect()
        except BaseException:
            self.close()
            raise
        if not self.quiet:
            print(f"vffnull live viewer: {self._url}", flush=True)
        return self

    def _read_urls(self) -> dict[str, str]:
        assert self.process is not None and self.process.stdout is not None
        out: dict[str, str] = {}
        buf = b""
        deadline = time.monotonic() + self.startup_timeout
        with selectors.DefaultSelector() as sel:
            sel.register(self.process.stdout, selectors.EVENT_READ)
            while len(out) < 2:
                left = deadline - time.monotonic()
                if left <= 0:
                    raise ViewerError(f"meshcat server did not start in time{self._log_tail()}")
                if not sel.select(timeout=min(left, 0.2)):
                    if self.process.poll() is not None:
                        break
                    continue
                chunk = os.read(self.process.stdout.fileno(), 4096)
                if not chunk:
                    break
                buf += chunk
                while b"\n" in buf:
                    line, buf = buf.split(b"\n", 1)
                    key, _, value = line.decode("utf-8", "replace").strip().partition("=")
                    if key in ("zmq_url", "web_url"):
                        out[key] = value
        if len(out) < 2:
            code = self.process.poll()
            raise ViewerError(f"meshcat server exited early (code {code}){self._log_tail()}")
        self.process.stdout.close()
        return out

    def _log_tail(self) -> str:
        if self._log is None:
            return ""
        try:
            self._log.seek(0)
            text = self._log.read().decode("utf-8", "replace")[-2000:]
        except (OSError, ValueError):
            return ""
        return f":\n{text}" if text.strip() else ""

    def _connect(self) -> None:
        import zmq

        Visualizer = _import_meshcat().Visualizer

        with contextlib.redirect_stdout(io.StringIO()):
            vis = Visualizer(zmq_url=self._zmq_url)
        sock = vis.window.zmq_socket
        sock.setsockopt(zmq.LINGER, 0)
        sock.setsockopt(zmq.RCVTIMEO, int(self.reply_timeout * 1000))
        sock.setsockopt(zmq.SNDTIMEO, int(self.reply_timeout * 1000))
        self._vis = vis

    def close(self) -> None:
        """Disconnect and stop the server's process group (idempotent)."""
        if self._atexit is not None:
            atexit.unregister(self._atexit)
            self._atexit = None
        if self._vis is not None:
            with contextlib.suppress(Exception):
                self._vis.window.zmq_socket.close(linger=0)
            self._vis = None
        proc = self.process
        if proc is not None:
            if proc.poll() is None:
                _kill_group(proc)
            if proc.stdout is not None:
                with contextlib.suppress(OSError):
                    proc.stdout.close()
        if self._log is not None:
            with contextlib.suppress(OSError):
                self._log.close()
            self._log = None
        self._scene = None

    def __enter__(self) -> LiveViewer:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __del__(self) -> None:
        with contextlib.suppress(Exception):
            if self.process is not None and self.process.poll() is None:
                _kill_group(self.process)

    # drawing -------------------------------------------------------------------------------
    def _sink(self) -> _WindowSink:
        if not self.running or self._vis is None:
            raise ViewerError("the live viewer is not running")
        return _WindowSink(self._vis.window)

    def send(self, commands: Sequence[dict[str, Any]]) -> None:
        """Send lowered meshcat commands (dicts) to the viewer."""
        sink = self._sink()
        for c in commands:
            sink.send(c)

    def load(
        self,
        model: Any,
        visual_model: Any,
        obstacles: Sequence[ObstacleShape] = (),
        *,
        camera: CameraView | Literal["auto"] | None = "auto",
        with_reference: bool = True,
    ) -> None:
        """Draw the robot, the obstacles and the reference point (replacing any scene).

        Args:
            model: The robot's ``pinocchio.Model``.
            visual_model: Its VISUAL ``pinocchio.GeometryModel``.
            obstacles: Obstacle shapes (an :class:`ObstacleTrack` works too: its positions
                are ignored here).
            camera: A camera view, ``"auto"`` to frame the scene at the first update (planar
                motion seen from above), or None to leave the camera alone.
            with_reference: Draw the reference point.
        """
        scene = _Scene(self.style)
        if self.style.force_scale is None:
            scene.force_scale = 0.01
        cmds = scene.load_commands(model, visual_model, obstacles, with_reference=with_reference)
        cmds.extend(scene.settings_commands(None))
        self._scene = scene
        self._visible = {}
        self._camera = camera
        self._framed = False
        self._pace = None
        self._last_tick = None
        if isinstance(camera, CameraView):
            cam_cmds, _ = scene.camera_commands(camera, shift_root=True)
            cmds.extend(cam_cmds)
            self._framed = True
        self.send(cmds)
        if not self.quiet:
            print(f"vffnull live viewer: force arrows {format_force_scale(scene.force_scale)}")

    @property
    def force_scale(self) -> float:
        """Force arrows' length per newton [m/N]."""
        if self._scene is None:
            return self.style.force_scale or 0.01
        return self._scene.force_scale

    def update(
        self,
        q: ArrayLike,
        obstacle_positions: ArrayLike | None = None,
        reference: ArrayLike | None = None,
        overlays: OverlayFrame | None = None,
    ) -> None:
        """Move everything to one time step.

        Args:
            q: Robot configuration, shape (nq,).
            obstacle_positions: Obstacle centres in the order given to :meth:`load`,
                shape (n_obstacles, 3) [m], or None to leave them.
            reference: Reference point, shape (3,) [m], or None to leave it.
            overlays: The field's pairs at this step, or None to leave them.
        """
        if self._scene is None:
            raise ViewerError("call load() before update()")
        scene = self._scene
        cmds = scene.frame_commands(q, obstacle_positions, reference, overlays, self._visible)
        if not self._framed and self._camera == "auto":
            cmds.extend(self._auto_camera(q, obstacle_positions, reference))
            self._framed = True
        self.send(cmds)

    def due(self, t: float, rate: float = 30.0) -> bool:
        """Whether :meth:`tick` at simulated time ``t`` [s] would draw (at most ``rate`` [1/s])."""
        return self._last_tick is None or t >= self._last_tick + 1.0 / rate - 1e-12

    def tick(
        self,
        t: float,
        q: ArrayLike,
        obstacle_positions: ArrayLike | None = None,
        reference: ArrayLike | None = None,
        overlays: OverlayFrame | None = None,
        *,
        rate: float = 30.0,
        speed: float = 1.0,
    ) -> bool:
        """Throttled :meth:`update` for a running simulation, paced to scaled real time.

        Draws at most ``rate`` times per second of simulated time and, before drawing, sleeps
        until ``(t - t_first) / speed`` seconds have passed since the first tick (a simulation
        slower than that simply runs as fast as it can). Compute costly overlays only when
        :meth:`due` says so.

        Args:
            t: Simulated time [s].
            q: Robot configuration, shape (nq,).
            obstacle_positions: Obstacle centres, shape (n_obstacles, 3) [m], or None.
            reference: Reference point, shape (3,) [m], or None.
            overlays: The field's pairs at this step, or None.
            rate: Largest number of updates per second of simulated time [1/s].
            speed: Playback speed relative to real time [-]; ``math.inf`` never sleeps.

        Returns:
            True if the view was updated.
        """
        if not self.due(t, rate):
            return False
        now = time.monotonic()
        if self._pace is None or (self._last_tick is not None and t < self._last_tick):
            self._pace = (float(t), now)  # first tick, or time went backwards (a new run)
        t0, w0 = self._pace
        if speed > 0 and math.isfinite(speed):
            pause = w0 + (float(t) - t0) / speed - now
            if pause > 0:
                time.sleep(pause)
        self.update(q, obstacle_positions, reference, overlays)
        self._last_tick = float(t)
        return True

    def _auto_camera(
        self, q: ArrayLike, obstacle_positions: ArrayLike | None, reference: ArrayLike | None
    ) -> list[dict[str, Any]]:
        """Frame the robot's reach (random configurations) with the current scene."""
        import pinocchio as pin

        scene = self._scene
        assert scene is not None
        model = scene.model
        rng = np.random.default_rng(0)
        lo = np.where(np.isfinite(model.lowerPositionLimit), model.lowerPositionLimit, -np.pi)
        hi = np.where(np.isfinite(model.upperPositionLimit), model.upperPositionLimit, np.pi)
        lo, hi = np.maximum(lo, -2 * np.pi), np.minimum(hi, 2 * np.pi)
        qs = [np.asarray(q, dtype=float).reshape(-1)]
        for _ in range(24):
            if model.nq == model.nv:  # plain revolute/prismatic joints: uniform in the limits
                qs.append(rng.uniform(lo, hi))
                continue
            try:
                qs.append(np.asarray(pin.randomConfiguration(model, lo, hi)))
            except Exception:
                break
        obs: list[tuple[ObstacleShape, NDArray[np.float64]]] = []
        if obstacle_positions is not None:
            pos = np.asarray(obstacle_positions, dtype=float).reshape(-1, 3)
            obs = list(zip(scene.obstacles, pos, strict=False))
        view, bounds = _scene_camera(scene, np.array(qs), obs, reference)
        # Restore the current configuration's geometry data (used by later updates).
        scene.robot_placements(q)
        cam_cmds, shift = scene.camera_commands(view, shift_root=True)
        return cam_cmds + scene.settings_commands(bounds, shift)

    def play(self, data: Any, *, speed: float = 1.0, rate: float = 30.0, loops: int = 1) -> None:
        """Play a recorded run in scaled real time (``load`` is done here).

        Args:
            data: A :class:`ReplayData` (or object with ``to_replay_data()``).
            speed: Playback speed relative to real time [-].
            rate: Updates per second of simulated time [1/s].
            loops: How many times to play it.
        """
        rd = _as_replay_data(data)
        self.load(rd.model, rd.visual_model, rd.obstacles, with_reference=rd.reference is not None)
        idx, _ = sample_frames(rd.t, rate)
        for _ in range(max(1, loops)):
            start = time.monotonic()
            for k in idx:
                due = start + (rd.t[k] - rd.t[0]) / speed
                pause = due - time.monotonic()
                if pause > 0:
                    time.sleep(pause)
                self.update(
                    rd.q[k],
                    np.array([o.positions[k] for o in rd.obstacles]).reshape(-1, 3),
                    None if rd.reference is None else rd.reference[k],
                    None if rd.overlays is None else rd.overlays.frame(int(k)),
                )


def _kill_group(proc: subprocess.Popen[bytes]) -> None:
    """Stop a process started with ``start_new_session=True`` and everything in its group."""
    try:
        pgid = os.getpgid(proc.pid)
    except ProcessLookupError:
        pgid = None
    for sig, wait in ((signal.SIGTERM, 3.0), (signal.SIGKILL, 3.0)):
        try:
            if pgid is not None:
                os.killpg(pgid, sig)
            else:
                proc.send_signal(sig)
        except (ProcessLookupError, PermissionError):
            pass
        try:
            proc.wait(timeout=wait)
            break
        except subprocess.TimeoutExpired:
            continue
    if pgid is not None:
        # Reap stragglers of the group, if any survived SIGTERM of the leader.
        with contextlib.suppress(ProcessLookupError, PermissionError):
            os.killpg(pgid, signal.SIGKILL)
