"""How the scene looks: colours, sizes, and the force arrows' scale."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["RGBA", "ViewerStyle", "auto_force_scale", "format_force_scale"]


#: A colour: red, green, blue, alpha, each in [0, 1].
RGBA = tuple[float, float, float, float]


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

    def obstacle_rgba(self, rgb: Sequence[float] | None) -> RGBA:
        """An obstacle's colour: its own ``rgb`` with this style's opacity, or (None) this
        style's obstacle colour."""
        if rgb is None:
            return self.obstacle_color
        return (float(rgb[0]), float(rgb[1]), float(rgb[2]), self.obstacle_color[3])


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


def _color_int(rgba: Sequence[float]) -> int:
    """A colour as three.js's ``0xRRGGBB`` integer (alpha dropped)."""
    r, g, b = (min(255, max(0, round(float(c) * 255))) for c in rgba[:3])
    return int(r) * 65536 + int(g) * 256 + int(b)


def _hex(rgba: Sequence[float] | None) -> str | None:
    """A colour as CSS ``#rrggbb`` (None stays None)."""
    return None if rgba is None else f"#{_color_int(rgba):06x}"
