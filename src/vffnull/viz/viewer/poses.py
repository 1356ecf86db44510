"""The poses of the field's segments and arrows (no library draws these overlays).

Each pair's witness segment and force arrow are unit objects along +y, turned, scaled and
moved per frame; the rotations and transforms are Pinocchio's (``Quaternion.FromTwoVectors``,
``XYZQUATToSE3``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__: list[str] = []


def _quat_y_to(d: NDArray[np.float64]) -> NDArray[np.float64]:
    """Quaternions (x, y, z, w) turning +y onto the unit vectors ``d``, (..., 3) -> (..., 4).

    Pinocchio's (Eigen's) ``Quaternion.FromTwoVectors``, which also turns +y onto -y.
    """
    import pinocchio as pin

    d = np.asarray(d, dtype=float)
    y = np.array([0.0, 1.0, 0.0])
    flat = d.reshape(-1, 3)
    out = np.array([pin.Quaternion.FromTwoVectors(y, di).coeffs() for di in flat])
    return out.reshape(*d.shape[:-1], 4)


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
    seg_q = _quat_y_to(seg_dir)
    ones = np.ones_like(seg_len)
    seg_scale = np.stack([ones, np.maximum(seg_len, 1e-6), ones], axis=-1)

    arrow = force * force_scale
    a_len = np.linalg.norm(arrow, axis=-1)
    has = a_len > 1e-6
    a_dir = np.where(has[..., None], arrow / np.maximum(a_len, _TINY)[..., None], [0, 1, 0])
    a_q = _quat_y_to(a_dir)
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
    import pinocchio as pin

    xyzquat = np.concatenate([np.asarray(pos, dtype=float), np.asarray(quat, dtype=float)])
    m = pin.XYZQUATToSE3(xyzquat).homogeneous
    m[:3, :3] *= np.asarray(scale, dtype=float)[None, :]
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
