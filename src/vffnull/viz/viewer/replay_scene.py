"""All the commands that show a recorded run, and the facts the replay page needs."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from vffnull.viz.viewer.animation import _animation_command
from vffnull.viz.viewer.data import ReplayData
from vffnull.viz.viewer.framing import _camera_commands, _scene_camera, _subsample
from vffnull.viz.viewer.scene import ROOT_PATH, _Scene
from vffnull.viz.viewer.style import ViewerStyle, _hex, auto_force_scale, format_force_scale

__all__: list[str] = []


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
    cam_cmds, shift = _camera_commands(scene.prefix, view, shift_root=shift_root)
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
    anim, duration = _animation_command(
        scene, data, fps, pairs=pairs, repetitions=math.inf if loop else 1
    )
    cmds.append(anim)
    info = {
        "title": data.title,
        "ending": data.ending,
        "duration": duration,
        # decimals of the time shown: enough for a run of a few milliseconds
        "time_digits": _time_digits(float(data.t[-1] - data.t[0])),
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
        # each obstacle's CSS colour, in the order of "obstacles"
        "obstacle_colors": [_hex(style.obstacle_rgba(o.color)) for o in data.obstacles],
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


def _time_digits(duration: float) -> int:
    """Decimals of the time shown for a run of ``duration`` [s]: 2 from 0.1 s up, 3 from
    0.01 s, 4 below (a run of a few milliseconds shows them)."""
    if duration <= 0.0:
        return 2
    return max(2, min(4, 1 + math.ceil(-math.log10(duration))))
