"""A whole run as one meshcat animation: the run sampled at a frame rate, and its tracks.

The animation is meshcat's own (``meshcat.animation.Animation`` of ``AnimationClip`` s and
``AnimationTrack`` s, lowered by ``meshcat.commands.SetAnimation``); the robot's quaternions
are Pinocchio's. The tracks are filled here rather than through ``Animation.at_frame``, which
writes every property at every frame: a track that does not move keeps two keys, and a field
overlay keeps keys only while it is visible (and one to hold it), sitting where it will appear
before it first does. Measured on the 10 s planar run at 30 frames/s: 7,159 keys and 64 kB
gzipped here, 14,448 keys and 95 kB through ``at_frame``; on the Panda's 2 s, 1,785 and
22 kB against 2,440 and 23 kB.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from vffnull.errors import StateError
from vffnull.viz.viewer.commands import _import_meshcat
from vffnull.viz.viewer.data import ReplayData
from vffnull.viz.viewer.poses import _continuous_quats, _pair_poses, _Pose
from vffnull.viz.viewer.scene import _Scene

__all__ = ["sample_frames"]


def _animation_command(
    scene: _Scene, data: ReplayData, fps: float, *, pairs: Sequence[int], repetitions: float
) -> tuple[dict[str, Any], float]:
    """The set_animation command playing the whole run in a loaded scene.

    Args:
        scene: The scene loaded with the run's robot, obstacles, reference and pairs.
        data: The run.
        fps: Frame rate the run is sampled at [1/s].
        pairs: The pairs to animate (those ever active).
        repetitions: How many times the animation plays (``math.inf``: forever).

    Returns:
        The command and the animation's duration [s].
    """
    import pinocchio as pin

    _import_meshcat()
    from meshcat.animation import Animation, AnimationClip, AnimationTrack
    from meshcat.commands import SetAnimation
    from meshcat.path import Path as MeshcatPath

    idx, frames = sample_frames(data.t, fps)
    animation = Animation(default_framerate=float(fps))

    def clip_for(path: str, tracks: list[Any]) -> None:
        clip = AnimationClip(tracks={tr.name: tr for tr in tracks}, fps=float(fps))
        animation.clips[MeshcatPath(tuple(p for p in path.split("/") if p))] = clip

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
    placements = np.array([scene.robot_placements(data.q[k]) for k in idx])  # (K, G, 4, 4)
    for g, path in enumerate(scene.geom_paths):
        if path is None:
            continue
        m = placements[:, g]
        pos = m[:, :3, 3]
        quat = np.array([pin.Quaternion(r).coeffs() for r in m[:, :3, :3]])
        _continuous_quats(quat)
        clip_for(path, [track("position", "vector3", pos), track("quaternion", "quaternion", quat)])
    # Obstacles and reference.
    for ob, path in zip(data.obstacles, scene.obstacle_paths, strict=False):
        clip_for(path, [track("position", "vector3", ob.positions[idx])])
    if data.reference is not None:
        clip_for(scene.reference_path, [track("position", "vector3", data.reference[idx])])
    # Field overlays.
    ov = data.overlays
    if ov is not None:
        for i in pairs:
            act = ov.active[idx, i]
            poses = _pair_poses(
                ov.witness_link[idx, i],
                ov.witness_obstacle[idx, i],
                ov.force[idx, i],
                scene.force_scale,
                scene.style.arrow_radius,
            )
            path = scene.pair_paths[i]
            for part, vis, pose in poses.parts(act):
                if not np.any(vis):
                    continue
                clip_for(f"{path}/{part}", _overlay_tracks(frames, vis, pose))
    cmd: dict[str, Any] = SetAnimation(animation, play=True, repetitions=repetitions).lower()
    return cmd, float(frames[-1] / fps)


def _overlay_tracks(
    frames: NDArray[np.float64],
    vis: NDArray[np.bool_],
    pose: _Pose,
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
