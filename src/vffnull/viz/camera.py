"""Camera placement for the 3-D view: frame a scene, and look at planar motion from above.

The functions here are pure numpy: they take world points [m] sampled over a run (robot
geometry corners, obstacle surfaces, reference points) and return a :class:`CameraView`
that :mod:`vffnull.viz.viewer` turns into meshcat camera commands.

A scene whose moving points all lie in one plane (the paper's 4-DOF arm moves in ``z = 0``) is
*planar*: it is viewed along the plane's normal, from far away with a narrow field of view, so
that the picture looks like an orthographic top view. Any other scene is viewed in perspective
from above and to the side, far enough away to frame its bounding sphere.

Kept: neither meshcat nor Pinocchio's viewer frames a scene (Pinocchio has fixed presets).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "PERSPECTIVE_FOV_DEG",
    "PLANAR_FOV_DEG",
    "CameraView",
    "bounding_box",
    "detect_plane",
    "frame_scene",
]

#: Vertical field of view of the near-orthographic top view of planar scenes [deg].
PLANAR_FOV_DEG = 20.0
#: Vertical field of view of the perspective view of 3-D scenes [deg].
PERSPECTIVE_FOV_DEG = 45.0

_Z = np.array([0.0, 0.0, 1.0])


@dataclass(frozen=True, eq=False)
class CameraView:
    """Where the camera sits and what it looks at.

    Attributes:
        position: Camera position in the world frame, shape (3,) [m].
        target: Point looked at (and orbited around), world frame, shape (3,) [m].
        fov: Vertical field of view [deg].
        planar: True when the scene was detected as planar and is viewed along its normal.
        normal: Unit normal of the plane of motion (planar scenes) or None.
        near: Near clipping distance [m].
        far: Far clipping distance [m].
    """

    position: NDArray[np.float64]
    target: NDArray[np.float64]
    fov: float
    planar: bool
    normal: NDArray[np.float64] | None
    near: float
    far: float


def bounding_box(points: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Axis-aligned bounding box of a cloud of points.

    Args:
        points: Points, shape (N, 3) or anything reshapeable to (-1, 3) [m]; non-finite rows
            are ignored.

    Returns:
        ``(lo, hi)``, each of shape (3,) [m]. An empty cloud gives a unit box around the origin.
    """
    p = np.asarray(points, dtype=float).reshape(-1, 3)
    p = p[np.all(np.isfinite(p), axis=1)]
    if p.size == 0:
        return np.full(3, -0.5), np.full(3, 0.5)
    return p.min(axis=0), p.max(axis=0)


def detect_plane(points: ArrayLike, *, rel_tol: float = 1e-6) -> NDArray[np.float64] | None:
    """Find the plane that holds all the points, if there is one.

    A cloud whose extent along world z is negligible is taken to lie in a ``z = const`` plane
    (normal +z) even when it is degenerate (collinear or a single point); otherwise the plane,
    if any, is the one through the centroid orthogonal to the least principal direction.

    Args:
        points: Points that move over the run, shape (N, 3) [m].
        rel_tol: Thickness of the plane relative to the cloud's size (largest extent, at least
            1 m) under which the cloud counts as planar.

    Returns:
        The unit normal (pointing towards +z when it has a z component, else with its first
        non-zero component positive), or None when the points span three dimensions.
    """
    p = np.asarray(points, dtype=float).reshape(-1, 3)
    p = p[np.all(np.isfinite(p), axis=1)]
    if p.shape[0] == 0:
        return _Z.copy()
    lo, hi = p.min(axis=0), p.max(axis=0)
    size = max(float(np.max(hi - lo)), 1.0)
    tol = rel_tol * size
    if hi[2] - lo[2] <= tol:
        return _Z.copy()
    centred = p - p.mean(axis=0)
    _, s, vt = np.linalg.svd(centred, full_matrices=False)
    if s.shape[0] < 3:
        return None
    # The singular value is sqrt(sum of squared distances to the plane): compare an RMS.
    if s[-1] / math.sqrt(p.shape[0]) > tol:
        return None
    n = vt[-1] / np.linalg.norm(vt[-1])
    if abs(n[2]) > 1e-9:
        return n if n[2] > 0 else -n
    first = n[np.flatnonzero(np.abs(n) > 1e-9)[0]]
    return n if first > 0 else -n


def frame_scene(
    lo: ArrayLike,
    hi: ArrayLike,
    *,
    plane_normal: ArrayLike | None = None,
    aspect: float = 4.0 / 3.0,
    margin: float = 1.15,
    view_direction: ArrayLike = (1.0, 0.75, 0.65),
) -> CameraView:
    """Place the camera so that a bounding box fills the view.

    Args:
        lo: Lower corner of the box to show, shape (3,) [m].
        hi: Upper corner, shape (3,) [m].
        plane_normal: Unit normal of the plane of motion for a planar scene (see
            :func:`detect_plane`), or None for a 3-D scene.
        aspect: Assumed width / height of the view, used to fit the box's width [-].
        margin: Factor (> 1) of free space around the box [-].
        view_direction: For 3-D scenes, direction from the target to the camera (world frame,
            need not be unit) [-].

    Returns:
        The camera view. A planar scene is seen from its normal side, along the normal, with
        a narrow field of view (:data:`PLANAR_FOV_DEG`); for ``z = const`` planes the camera
        is offset by a hair towards -y so that world +y points up on screen.
    """
    lo_a = np.asarray(lo, dtype=float).reshape(3)
    hi_a = np.asarray(hi, dtype=float).reshape(3)
    centre = 0.5 * (lo_a + hi_a)
    half = np.maximum(0.5 * (hi_a - lo_a), 1e-3)
    if plane_normal is not None:
        n = np.asarray(plane_normal, dtype=float).reshape(3)
        n = n / np.linalg.norm(n)
        fov = PLANAR_FOV_DEG
        # Screen axes: world +z is "up" for the orbit controls unless we look along z.
        if abs(n[2]) > 0.999:
            up = np.array([0.0, 1.0, 0.0])
        else:
            up = _Z - n * n[2]
            up /= np.linalg.norm(up)
        right = np.cross(up, n)
        corners = _corners(lo_a, hi_a) - centre
        half_w = float(np.max(np.abs(corners @ right)))
        half_h = float(np.max(np.abs(corners @ up)))
        depth = float(np.max(np.abs(corners @ n)))
        tan = math.tan(math.radians(fov) / 2.0)
        dist = margin * max(half_h / tan, half_w / (tan * aspect), 1e-2) + depth
        position = centre + dist * n
        if abs(n[2]) > 0.999:
            # Orbit controls look along their "up" (world z) degenerately: nudge the camera
            # towards -y so that the screen's up direction is +y.
            position = position - 1e-4 * dist * up
        near = max(1e-3, 0.05 * (dist - depth))
        far = 4.0 * (dist + depth)
        return CameraView(position, centre, fov, True, n, near, far)
    d = np.asarray(view_direction, dtype=float).reshape(3)
    d = d / np.linalg.norm(d)
    fov = PERSPECTIVE_FOV_DEG
    up = _Z - d * d[2]
    if np.linalg.norm(up) < 1e-6:
        up = np.array([0.0, 1.0, 0.0])
    up /= np.linalg.norm(up)
    right = np.cross(up, d)
    corners = _corners(lo_a, hi_a) - centre
    tan_v = math.tan(math.radians(fov) / 2.0)
    tan_h = tan_v * aspect
    along = corners @ d  # towards the camera
    need_v = along + margin * np.abs(corners @ up) / tan_v
    need_h = along + margin * np.abs(corners @ right) / tan_h
    dist = float(max(np.max(need_v), np.max(need_h), 1e-2))
    position = centre + dist * d
    radius = float(np.linalg.norm(half))
    near = max(1e-3, 0.02 * max(dist - radius, 1e-2))
    far = 4.0 * (dist + radius)
    return CameraView(position, centre, fov, False, None, near, far)


def _corners(lo: NDArray[np.float64], hi: NDArray[np.float64]) -> NDArray[np.float64]:
    """The 8 corners of an axis-aligned box, shape (8, 3) [m]."""
    idx = np.array([[i >> 2 & 1, i >> 1 & 1, i & 1] for i in range(8)], dtype=bool)
    return np.where(idx, hi, lo)
