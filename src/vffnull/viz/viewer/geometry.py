"""three.js JSON of meshes: materials, primitive and triangle geometries, capsules."""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from vffnull.viz.viewer.commands import _col_major
from vffnull.viz.viewer.style import _color_int

__all__ = ["capsule_mesh"]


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


def _triangles(geom: Any) -> Iterator[tuple[int, int, int]]:
    """Vertex indices of a coal BVH model's triangles."""
    for k in range(geom.num_tris):
        tri = geom.tri_indices(k)
        yield int(tri[0]), int(tri[1]), int(tri[2])
