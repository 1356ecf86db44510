"""Rotations, quaternions and 4x4 transforms; the poses of the field's segments and arrows."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__: list[str] = []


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


#: Poses of a node: positions (..., 3) [m], quaternions (x, y, z, w) (..., 4), scales (..., 3).
_Pose = tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]


@dataclass(frozen=True, eq=False)
class _PairPose:
    """Node poses of one pair's segment, arrow shaft and arrow head (each (pos, quat, scale))."""

    seg: _Pose
    shaft: _Pose
    head: _Pose
    has_force: NDArray[np.bool_]

    def parts(self, active: NDArray[np.bool_]) -> tuple[tuple[str, NDArray[np.bool_], _Pose], ...]:
        """Each part's node name, visibility and poses, given where the pair is active."""
        arrow = active & self.has_force
        return (
            ("segment", active, self.seg),
            ("shaft", arrow, self.shaft),
            ("head", arrow, self.head),
        )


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


def _continuous_quats(quat: NDArray[np.float64]) -> None:
    """Flip signs in place so that consecutive quaternions are in the same hemisphere."""
    for k in range(1, quat.shape[0]):
        if float(np.dot(quat[k], quat[k - 1])) < 0.0:
            quat[k] = -quat[k]
