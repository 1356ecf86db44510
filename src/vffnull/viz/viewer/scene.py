"""vffnull's objects in meshcat's scene tree, and the commands that load and move them.

The scene lives under :data:`ROOT_PATH` in meshcat's tree: ``robot/<geometry>``,
``obstacles/<name>``, ``reference`` and ``field/<pair>/{segment,shaft,head}``. Witness
segments are drawn as thin cylinders between the witness points, forces as arrows starting
at the link's witness point, ``ViewerStyle.force_scale`` metres long per newton.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from vffnull.errors import StateError
from vffnull.viz.viewer.commands import _set_object, _set_property, _set_transform
from vffnull.viz.viewer.data import ObstacleShape, OverlayFrame
from vffnull.viz.viewer.geometry import _cylinder_geom, _sphere_geom
from vffnull.viz.viewer.grid import _grid_commands
from vffnull.viz.viewer.objects import _obstacle_object
from vffnull.viz.viewer.poses import (
    _HEAD_LENGTH_FACTOR,
    _HEAD_RADIUS_FACTOR,
    _pair_poses,
    _translation,
    _trs,
)
from vffnull.viz.viewer.recorder import _Ids, _lowered, _mesh, _robot_commands, _safe
from vffnull.viz.viewer.style import ViewerStyle

__all__ = ["ROOT_PATH"]


#: Root of vffnull's objects in meshcat's scene tree.
ROOT_PATH = "/meshcat/vffnull"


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
            cmds.extend(_grid_commands(self.ids, self.prefix, bounds))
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
        robot, self.geom_paths = _robot_commands(
            self.ids, self.style, model, visual_model, self.robot_path
        )
        cmds.extend(robot)
        self.obstacles = tuple(obstacles)
        self.obstacle_paths = []
        for ob in self.obstacles:
            path = f"{self.prefix}/obstacles/{_safe(ob.name)}"
            self.obstacle_paths.append(path)
            cmds.append(_set_object(path, _obstacle_object(self.ids, self.style, ob)))
        if with_reference:
            # A marker: drawn over everything (it usually sits inside the tip).
            geom = _sphere_geom(self.style.reference_radius)
            ref = _lowered(self.ids, _mesh(geom, self.style.reference_color, depthTest=False))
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
            seg = _lowered(
                self.ids,
                _mesh(
                    _cylinder_geom(1.0, st.segment_radius, st.segment_radius, 12), st.segment_color
                ),
                unit_up,
            )
            shaft = _lowered(
                self.ids, _mesh(_cylinder_geom(1.0, r, r, 16), st.force_color), unit_up
            )
            cone = _cylinder_geom(head_len, 0.0, _HEAD_RADIUS_FACTOR * r, 16)
            head = _lowered(self.ids, _mesh(cone, st.force_color), head_up)
            cmds.append(_set_object(f"{path}/segment", seg))
            cmds.append(_set_object(f"{path}/shaft", shaft))
            cmds.append(_set_object(f"{path}/head", head))
            for part in ("segment", "shaft", "head"):
                cmds.append(_set_property(f"{path}/{part}", "visible", False))
        return cmds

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
            parts = poses.parts(overlays.active)
            for i in range(overlays.n_pairs):
                path = self.pair_paths[i]
                for part, visible, pose in parts:
                    node = f"{path}/{part}"
                    vis = bool(visible[i])
                    if vis:
                        m = _trs(pose[0][i], pose[1][i], pose[2][i])
                        cmds.append(_set_transform(node, m))
                    if visible_cache.get(node) is not vis:
                        cmds.append(_set_property(node, "visible", vis))
                        visible_cache[node] = vis
        return cmds
