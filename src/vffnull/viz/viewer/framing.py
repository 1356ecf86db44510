"""Framing a scene: the points it spans over a run, and meshcat's camera commands.

Kept: Pinocchio's viewer has fixed camera presets, and its ``setCameraPosition`` and
``setCameraTarget`` call ``Visualizer.set_cam_pos`` and ``set_cam_target``, which meshcat 0.3.2
does not have; meshcat has no framing at all. Here the camera frames what the run sweeps
(geometry corners, joints, obstacles, reference; a planar motion is seen from above, see
:mod:`vffnull.viz.camera`).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from vffnull.viz.camera import CameraView, bounding_box, detect_plane, frame_scene
from vffnull.viz.viewer.commands import _set_property, _set_transform
from vffnull.viz.viewer.data import ObstacleShape
from vffnull.viz.viewer.poses import _translation
from vffnull.viz.viewer.scene import _Scene

__all__: list[str] = []


def _camera_commands(
    prefix: str, view: CameraView, *, shift_root: bool
) -> tuple[list[dict[str, Any]], NDArray[np.float64]]:
    """Place meshcat's default camera.

    meshcat's orbit controls always look at (and orbit around) the world origin unless
    the page moves their target (the replay page does). With ``shift_root`` the whole
    vffnull scene is translated by ``-view.target`` instead, so that a plain meshcat page
    (live viewer, :func:`show`) looks at the scene's centre.

    Args:
        prefix: The scene's root path.
        view: Where the camera sits and what it looks at.
        shift_root: Translate the scene root by ``-view.target``.

    Returns:
        The commands and the translation applied to the scene root [m].
    """
    if shift_root:
        shift = -np.asarray(view.target, dtype=float)
        pos = np.asarray(view.position, dtype=float) + shift
        cmds = [_set_transform(prefix, _translation(shift))]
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
        if a.size == 0:  # (a robot drawn with no geometry at all)
            continue
        pts = a.reshape(-1, 3)
        every.append(pts)
        span = np.max(np.ptp(a, axis=0), axis=-1) if a.shape[0] > 1 else np.zeros(a.shape[1])
        sel = span > tol
        if np.any(sel):
            moving.append(a[:, sel, :].reshape(-1, 3))
    return np.concatenate(moving or every or [np.zeros((1, 3))])


def _subsample(n: int, k: int) -> NDArray[np.intp]:
    """At most ``k`` indices spread over ``range(n)``, first and last included."""
    if n <= k:
        return np.arange(n, dtype=np.intp)
    return np.unique(np.linspace(0, n - 1, k).round().astype(np.intp))


def _reach_commands(
    scene: _Scene, q: ArrayLike, obstacle_positions: ArrayLike | None, reference: ArrayLike | None
) -> list[dict[str, Any]]:
    """Camera and grid framing the robot's reach (random configurations) in a loaded scene.

    Args:
        scene: A loaded scene, left at configuration ``q``.
        q: The current configuration, shape (nq,).
        obstacle_positions: The obstacles' current centres, shape (n_obstacles, 3) [m], or None.
        reference: The current reference point, shape (3,) [m], or None.

    Returns:
        The camera commands (the scene root shifted to look at the centre) and the settings.
    """
    import pinocchio as pin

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
    cam_cmds, shift = _camera_commands(scene.prefix, view, shift_root=True)
    return cam_cmds + scene.settings_commands(bounds, shift)
