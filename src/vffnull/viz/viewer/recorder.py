"""meshcat and Pinocchio build the scene's objects; a recording window keeps their commands.

``meshcat.Visualizer(window=...)`` accepts any object with a ``send(command)`` method, so a
:class:`_Recorder` there makes meshcat lower its commands (``set_object`` with three.js JSON,
``set_transform``, ``set_property``, ``delete``) into plain dicts with no server, no ZMQ socket
and no network. Those dicts are what ``replay.html`` inlines and what the live viewer sends.

The robot is loaded by Pinocchio's ``pinocchio.visualize.MeshcatVisualizer`` into such a
visualizer (:func:`_robot_commands`): its primitives (boxes, spheres, cylinders, cones,
capsules, ellipsoids, convex hulls, planes), its mesh files (Collada with its own materials and
textures as data URLs, STL, OBJ) and its colours from the URDF. Measured against the code it
replaced (the Panda's 11 Collada meshes, 2 s): the same ``_meshfile_object`` commands and the
same 6.0 MB page; loading the robot takes 34 ms instead of 8.5 ms, the whole page 0.78 s
instead of 1.29 s (Pinocchio's quaternions replaced a Python loop). Screenshots of the replays
differ from the old ones only in tessellation (meshcat's spheres and cylinders have 20 and 50
sides, the old ones 24 and 32): 0.02 % of the pixels by more than 16 levels.
A Collada file's textures now come inlined as data URLs: ANYmal's page grows from 4.3 MB to
13.2 MB. That page fails in meshcat's browser Collada loader, before and after ("Cannot set
properties of null (setting 'material')"), so whether the textures show is not measured.

What vffnull adds, and why:

* node names: ``<root>/robot/<geometry>`` with the name made path-safe and unique (Pinocchio
  uses the raw name under ``visuals/``, so a ``/`` in a name would nest nodes);
* the mesh scale goes into the object's own matrix: Pinocchio multiplies it into every
  ``set_transform``, which an animation's position/quaternion tracks cannot carry;
* ``ViewerStyle(meshes="compact")`` and a ``robot_color`` over Collada meshes draw coal's
  triangles (Pinocchio would embed the file, whose own materials it keeps);
* uuids numbered in order (:func:`_renumber`): meshcat draws them from ``uuid.uuid1``, so the
  same run would give a different page each time.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from vffnull.viz.viewer.commands import _col_major, _import_meshcat
from vffnull.viz.viewer.style import ViewerStyle

__all__: list[str] = []


class _Ids:
    """Deterministic uuids, so that the same data gives the same page."""

    def __init__(self) -> None:
        self.n = 0

    def __call__(self, kind: str) -> str:
        self.n += 1
        return f"vffnull-{kind}-{self.n:06d}"


class _Recorder:
    """A meshcat window that keeps the lowered commands instead of sending them."""

    def __init__(self) -> None:
        self.commands: list[dict[str, Any]] = []

    def send(self, command: Any) -> None:
        self.commands.append(command.lower())


def _visualizer(path: str, recorder: _Recorder) -> Any:
    """A ``meshcat.Visualizer`` at ``path`` (e.g. ``/meshcat/vffnull``) writing to ``recorder``."""
    meshcat = _import_meshcat()
    from meshcat.path import Path as MeshcatPath

    entries = tuple(p for p in path.split("/") if p)
    return meshcat.Visualizer.view_into(recorder, MeshcatPath(entries))


_UUID_KINDS = {"geometries": "geom", "materials": "mat", "textures": "tex", "images": "img"}
_UUID_REFS = ("geometry", "material", "map", "image")


def _renumber(ids: _Ids, obj: dict[str, Any]) -> dict[str, Any]:
    """Replace meshcat's random uuids in a lowered three.js object by ``ids``' (in place)."""
    new: dict[str, str] = {}
    for field, kind in _UUID_KINDS.items():
        for entry in obj.get(field, ()):
            new[entry["uuid"]] = entry["uuid"] = ids(kind)
    for entry in [obj["object"], *(e for f in _UUID_KINDS for e in obj.get(f, ()))]:
        for key in _UUID_REFS:
            ref = entry.get(key)
            if isinstance(ref, str) and ref in new:
                entry[key] = new[ref]
    obj["object"]["uuid"] = ids("obj")
    return obj


def _lowered(ids: _Ids, mesh: Any, matrix: NDArray[np.float64] | None = None) -> dict[str, Any]:
    """A meshcat object lowered to three.js JSON, its uuids renumbered.

    ``matrix`` (4x4) is the object's own transform. meshcat writes a geometry's intrinsic
    transform row by row where three.js reads it column by column, so it is set here instead.
    """
    obj: dict[str, Any] = mesh.lower()
    obj["object"]["matrix"] = _col_major(np.eye(4) if matrix is None else matrix)
    return _renumber(ids, obj)


_MESH_FILE_TYPES = ("_meshfile_object", "_meshfile_geometry", "_meshfile")


def _robot_commands(
    ids: _Ids, style: ViewerStyle, model: Any, visual_model: Any, root: str
) -> tuple[list[dict[str, Any]], list[str | None]]:
    """The set_object commands of the robot's visual geometry, through Pinocchio's loader.

    Args:
        ids: The scene's uuid source.
        style: The robot's colour and how meshes are embedded.
        model: The robot's ``pinocchio.Model``.
        visual_model: Its VISUAL ``pinocchio.GeometryModel``.
        root: The robot's node, e.g. ``/meshcat/vffnull/robot``.

    Returns:
        The commands, and each geometry object's node path (None where Pinocchio could not
        draw it; it warns with the object's name).
    """
    import coal
    import pinocchio as pin

    _import_meshcat()
    from pinocchio.visualize import MeshcatVisualizer

    class _Loader(MeshcatVisualizer):
        node = ""

        def getViewerNodeName(self, geometry_object: Any, geometry_type: Any) -> str:
            del geometry_object, geometry_type
            return self.node

    recorder = _Recorder()
    loader = _Loader(model, None, visual_model)
    loader.viewer = _visualizer(root, recorder)
    color = None if style.robot_color is None else list(style.robot_color)
    paths: list[str | None] = []
    for name, go in zip(_node_names(visual_model), visual_model.geometryObjects, strict=True):
        suffix = str(go.meshPath).lower().rsplit(".", 1)[-1] if go.meshPath else ""
        drawn = go
        triangles = isinstance(go.geometry, coal.BVHModelBase) and go.geometry.num_vertices > 0
        if triangles and (style.meshes == "compact" or (color is not None and suffix == "dae")):
            drawn = go.copy()
            drawn.meshPath = ""  # no file: Pinocchio draws coal's (scaled) triangles
        loader.node = name
        before = len(recorder.commands)
        loader.loadViewerGeometryObject(drawn, pin.GeometryType.VISUAL, color)
        new = recorder.commands[before:]
        paths.append(f"{root}/{name}" if new else None)
        for cmd in new:
            obj = cmd["object"]
            inner = obj["object"]
            geoms = obj.get("geometries", ())
            if inner["type"] in _MESH_FILE_TYPES or any(
                g.get("type") in _MESH_FILE_TYPES for g in geoms
            ):
                scale = np.diag([*np.asarray(go.meshScale, dtype=float).reshape(3), 1.0])
                own = np.asarray(inner["matrix"], dtype=float).reshape(4, 4).T
                inner["matrix"] = _col_major(own @ scale)
            _renumber(ids, obj)
    return recorder.commands, paths


def _safe(name: str) -> str:
    return "".join(ch if ch.isalnum() or ch in "-_." else "_" for ch in name) or "_"


def _node_names(visual_model: Any) -> list[str]:
    """Path-safe, distinct node names of the geometry objects, in their order."""
    names: list[str] = []
    used: set[str] = set()
    for i, go in enumerate(visual_model.geometryObjects):
        name = _safe(go.name)
        while name in used:
            name += f"_{i}"
        used.add(name)
        names.append(name)
    return names


def _mesh(geometry: Any, rgba: Sequence[float], **material: Any) -> Any:
    """A meshcat Phong mesh of ``geometry`` in colour ``rgba`` (extra material properties)."""
    _import_meshcat()
    import meshcat.geometry as mg

    from vffnull.viz.viewer.style import _color_int

    alpha = float(rgba[3]) if len(rgba) > 3 else 1.0
    mat = mg.MeshPhongMaterial(color=_color_int(rgba), opacity=alpha, **material)
    return mg.Mesh(geometry, mat)
