"""What vffnull reads of a URDF before Pinocchio builds it: joints, mimic joints, mesh files.

The URDF is parsed by yourdfpy (``yourdfpy.URDF.load`` without its scene graph and without
loading meshes: 2 ms for the Panda, 17 ms for Talos's 60 links, against seconds for Pinocchio
and coal to load the meshes). yourdfpy reads every URDF of example-robot-data that Pinocchio
reads, gives the joints' types and ``<mimic>`` elements and each link's visual and collision
meshes. Mesh paths are resolved by :func:`resolve_mesh_path`, which follows Pinocchio's rule;
it is also the parsed URDF's ``filename_handler`` (so that ``validate_filenames`` or meshes
loaded from it find the same files), in place of yourdfpy's default, which also tries the
URDF's parent folders and drops the package name, and so finds meshes Pinocchio does not.
yourdfpy does not refuse malformed XML (it recovers and logs), so
:func:`~vffnull.model.urdf_checks.check_urdf` parses the XML strictly first.

Pinocchio's rule (``retrieveResourcePath`` with the folders of ``buildGeomFromUrdf``): a
``package://rest`` or ``model://rest`` path is ``folder + "/" + rest`` for the first folder
where that file exists, the folders being the given ones, then ``$ROS_PACKAGE_PATH``'s, then
``share`` below each ``$AMENT_PREFIX_PATH`` entry. The text is joined, not a path, so
``package:///pkg/mesh.stl`` (three slashes) is ``folder//pkg/mesh.stl``, below the folder. A
relative path is looked up below the same folders (not the current folder), ``file://abs``
and an absolute path are used as they are.
"""

from __future__ import annotations

import io
import logging
import os
from collections.abc import Iterable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import NamedTuple

import numpy as np
import yourdfpy

__all__ = [
    "MeshFile",
    "MimicJoint",
    "UrdfDescription",
    "read_description",
    "resolve_mesh_path",
    "search_folders",
]

_PACKAGE_SCHEMES = ("package", "model")


class MimicJoint(NamedTuple):
    """A joint whose value follows another's: ``q = multiplier * q_master + offset``.

    Attributes:
        name: The mimic joint.
        master: The joint it follows.
        multiplier: The factor (1 when the URDF gives none).
        offset: The offset [rad] or [m] (0 when the URDF gives none).
    """

    name: str
    master: str
    multiplier: float
    offset: float


class MeshFile(NamedTuple):
    """A ``<mesh>`` of a link.

    Attributes:
        link: The link's name.
        kind: ``"visual"`` or ``"collision"``.
        filename: The ``filename`` attribute as written in the URDF.
        path: The file it resolves to, or None when it cannot be found.
    """

    link: str
    kind: str
    filename: str
    path: Path | None


class UrdfDescription(NamedTuple):
    """The parts of a URDF that vffnull checks before Pinocchio builds it.

    Attributes:
        urdf: The parsed URDF (yourdfpy; no scene graph, no meshes loaded).
        links: The links' names in file order.
        joint_types: Joint name -> URDF joint type, in file order.
        mimics: Mimic joint name -> its relation, for every joint with a ``<mimic>``.
        meshes: Every visual and collision mesh, link by link.
        folders: The folders mesh paths were looked up in, each once, in search order.
    """

    urdf: yourdfpy.URDF
    links: tuple[str, ...]
    joint_types: dict[str, str]
    mimics: dict[str, MimicJoint]
    meshes: tuple[MeshFile, ...]
    folders: tuple[Path, ...]

    def meshes_at(self, path: str | os.PathLike[str]) -> list[MeshFile]:
        """The meshes that resolve to the file ``path`` (compared after normalisation)."""
        target = os.path.normpath(os.fspath(path))
        return [m for m in self.meshes if m.path is not None and os.path.normpath(m.path) == target]


def unique_folders(folders: Iterable[str | os.PathLike[str]]) -> list[Path]:
    """The folders in order, each once (compared after normalisation), empty entries dropped."""
    out: list[Path] = []
    seen: set[str] = set()
    for folder in folders:
        text = os.fspath(folder)
        if not text:
            continue
        key = os.path.normpath(text)
        if key not in seen:
            seen.add(key)
            out.append(Path(text))
    return out


def search_folders(package_dirs: Sequence[str | os.PathLike[str]]) -> tuple[Path, ...]:
    """The folders Pinocchio looks mesh paths up in, in its order, each once.

    Args:
        package_dirs: The folders given to Pinocchio (searched first).

    Returns:
        ``package_dirs``, then the entries of ``$ROS_PACKAGE_PATH``, then ``<prefix>/share``
        for each entry of ``$AMENT_PREFIX_PATH`` (Pinocchio adds these two itself).
    """
    ros = os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep)
    ament = [
        os.path.join(p, "share")
        for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep)
        if p
    ]
    return tuple(unique_folders([*package_dirs, *ros, *ament]))


def resolve_mesh_path(filename: str, folders: Sequence[Path]) -> Path | None:
    """Resolve a URDF mesh ``filename`` the way Pinocchio does (see the module's docstring).

    Args:
        filename: The ``filename`` attribute: ``package://pkg/rel``, ``model://pkg/rel``,
            ``file:///abs``, an absolute path or a path relative to one of ``folders``.
        folders: The folders to search, in order (:func:`search_folders`).

    Returns:
        The existing file, or None when it cannot be found (or has a scheme Pinocchio does not
        handle).
    """
    scheme, sep, rest = filename.partition("://")
    if sep:
        if scheme == "file":
            candidate = Path(rest)
            return candidate if candidate.is_file() else None
        if scheme not in _PACKAGE_SCHEMES:
            return None
    else:
        rest = filename
        if Path(filename).is_absolute():
            return Path(filename) if Path(filename).is_file() else None
    for folder in folders:
        candidate = Path(os.fspath(folder) + "/" + rest)  # joined as text, like Pinocchio
        if candidate.is_file():
            return candidate
    return None


@contextmanager
def _quiet_yourdfpy() -> Iterator[None]:
    """yourdfpy's log records dropped for the duration (its logger's level restored after)."""
    logger = logging.getLogger("yourdfpy")
    level = logger.level
    logger.setLevel(logging.CRITICAL + 1)
    try:
        yield
    finally:
        logger.setLevel(level)


def read_description(urdf: Path, content: bytes, folders: Sequence[Path]) -> UrdfDescription:
    """Parse a URDF with yourdfpy and resolve its mesh paths.

    Args:
        urdf: The URDF file (for its name in the parsed model).
        content: The file's bytes (already checked to be well-formed XML).
        folders: The folders mesh paths are looked up in (:func:`search_folders`).

    Raises:
        KeyError, ValueError, TypeError, AttributeError: yourdfpy cannot read an element
            (a required attribute missing, a number that is not one); the caller words them.
    """

    def handler(filename: str) -> str:
        found = resolve_mesh_path(filename, folders)
        return str(found) if found is not None else filename

    # yourdfpy logs what its XML parser recovers from and numpy warns about non-finite
    # origins: Pinocchio's parse, which follows, words the error for the user
    with _quiet_yourdfpy(), np.errstate(all="ignore"):
        parsed = yourdfpy.URDF.load(
            io.BytesIO(content),
            build_scene_graph=False,
            build_collision_scene_graph=False,
            load_meshes=False,
            load_collision_meshes=False,
            filename_handler=handler,
            mesh_dir=str(urdf.parent),
        )
    robot = parsed.robot
    mimics = {
        j.name: MimicJoint(
            j.name, str(j.mimic.joint), float(j.mimic.multiplier), float(j.mimic.offset)
        )
        for j in robot.joints
        if j.mimic is not None
    }
    meshes = []
    for link in robot.links:
        for kind, elements in (("visual", link.visuals), ("collision", link.collisions)):
            for element in elements:
                mesh = element.geometry.mesh if element.geometry is not None else None
                if mesh is not None:
                    filename = str(mesh.filename or "")
                    meshes.append(
                        MeshFile(link.name, kind, filename, resolve_mesh_path(filename, folders))
                    )
    return UrdfDescription(
        urdf=parsed,
        links=tuple(str(link.name) for link in robot.links),
        joint_types={str(j.name): str(j.type or "") for j in robot.joints},
        mimics=mimics,
        meshes=tuple(meshes),
        folders=tuple(folders),
    )
