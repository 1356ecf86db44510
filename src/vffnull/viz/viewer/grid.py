"""A horizontal grid under the scene, spaced to suit its size.

Kept: meshcat's own grid is 20 m wide with 0.5 m cells whatever the scene. The lines are
meshcat's ``LineSegments`` with a ``LineBasicMaterial`` drawn on one side only (meshcat's
default, both sides, draws the translucent lines twice: 2.8 % of the UR5 replay's pixels came
out darker).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from vffnull.viz.viewer.commands import _import_meshcat, _set_object
from vffnull.viz.viewer.recorder import _Ids, _lowered
from vffnull.viz.viewer.style import _color_int

__all__: list[str] = []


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


def _grid_commands(
    ids: _Ids, prefix: str, bounds: tuple[NDArray[np.float64], NDArray[np.float64]]
) -> list[dict[str, Any]]:
    """A horizontal grid under the scene: minor lines and the world x and y axes.

    Args:
        ids: The scene's uuid source.
        prefix: The scene's root path; the grid goes under ``<prefix>/grid``.
        bounds: The scene's bounding box ``(lo, hi)`` [m]: the grid spans it (and more)
            just below it, in cells of a round size.

    Returns:
        The commands drawing the grid (cell-long segments: software renderers drop whole
        lines that cross the camera's near plane).
    """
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
    _import_meshcat()
    import meshcat.geometry as mg

    cmds = []
    for name, parts, color, opacity in (
        ("minor", minor, (0.45, 0.47, 0.5, 1.0), 0.55),
        ("axes", axes, (0.15, 0.15, 0.18, 1.0), 0.9),
    ):
        path = f"{prefix}/grid/{name}"
        if not parts:
            cmds.append({"type": "delete", "path": path})
            continue
        pts = np.concatenate(parts).astype(np.float32)
        mat = mg.LineBasicMaterial(
            color=_color_int(color), side=0, transparent=True, opacity=opacity, depthWrite=False
        )
        lines = mg.LineSegments(mg.PointsGeometry(pts.T), mat)
        cmds.append(_set_object(path, _lowered(ids, lines)))
    return cmds
