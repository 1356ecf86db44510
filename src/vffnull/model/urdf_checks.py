"""Checks on a URDF file before Pinocchio reads it: XML, base joint, meshes.

Pinocchio's own errors on a bad URDF are terse (or a crash); these checks name the file, the
element and what is valid first.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Sequence
from pathlib import Path

from vffnull.errors import ModelError

__all__ = ["check_urdf", "resolve_mesh_path"]

_SUPPORTED_JOINTS = ("revolute", "continuous", "prismatic", "fixed")


def resolve_mesh_path(filename: str, urdf: Path, package_dirs: Sequence[Path]) -> Path | None:
    """Resolve a URDF mesh ``filename`` the way Pinocchio does.

    Args:
        filename: The ``filename`` attribute: ``package://pkg/rel``, ``file://abs`` or a path
            (relative paths are relative to the URDF's folder).
        urdf: The URDF file.
        package_dirs: Folders that hold packages (``pkg/rel`` is looked up below each).

    Returns:
        The existing file, or None when it cannot be found.
    """
    if filename.startswith("package://"):
        rel = filename[len("package://") :]
        for folder in package_dirs:
            candidate = folder / rel
            if candidate.is_file():
                return candidate
        return None
    if filename.startswith("file://"):
        candidate = Path(filename[len("file://") :])
    else:
        candidate = Path(filename)
        if not candidate.is_absolute():
            candidate = urdf.parent / candidate
    return candidate if candidate.is_file() else None


def check_urdf(urdf: Path, package_dirs: Sequence[Path]) -> None:
    """Validate what vffnull needs of a URDF before Pinocchio parses it.

    Args:
        urdf: The URDF file.
        package_dirs: Folders where ``package://`` mesh paths are looked up.

    Raises:
        ModelError: The file is missing or unreadable, is not well-formed XML, has no
            ``<robot>`` root, has a floating or planar joint (vffnull controls fixed-base arms),
            a joint type vffnull does not control, or a mesh that cannot be found.
    """
    if not urdf.is_file():
        raise ModelError(f"{urdf}: no such URDF file")
    try:
        root = ET.parse(urdf).getroot()
    except ET.ParseError as exc:
        raise ModelError(f"{urdf}: malformed XML: {exc}") from exc
    except OSError as exc:
        raise ModelError(f"{urdf}: cannot read: {exc}") from exc
    if root.tag != "robot":
        raise ModelError(f"{urdf}: the root element is <{root.tag}>, a URDF's is <robot>")
    links = {link.get("name") for link in root.findall("link")}
    for joint in root.findall("joint"):
        for end in ("parent", "child"):
            element = joint.find(end)
            target = element.get("link") if element is not None else None
            if target not in links:
                raise ModelError(
                    f"{urdf}: joint {joint.get('name', '?')!r}: {end} link {target!r} is not a "
                    f"<link> of this URDF; links: {', '.join(sorted(str(x) for x in links))}"
                )
        kind = joint.get("type", "")
        name = joint.get("name", "?")
        if kind in ("floating", "planar"):
            raise ModelError(
                f"{urdf}: joint {name!r} is of type {kind!r}: vffnull controls fixed-base arms; "
                "make the base fixed (type 'fixed') or remove the joint"
            )
        if kind not in _SUPPORTED_JOINTS:
            raise ModelError(
                f"{urdf}: joint {name!r} has type {kind!r}; "
                f"valid types are {', '.join(_SUPPORTED_JOINTS)}"
            )
    for link in root.iter("link"):
        for kind in ("visual", "collision"):
            for element in link.findall(kind):
                for mesh in element.iter("mesh"):
                    filename = mesh.get("filename", "")
                    if resolve_mesh_path(filename, urdf, package_dirs) is None:
                        where = ", ".join(str(p) for p in package_dirs) or "none"
                        raise ModelError(
                            f"{urdf}: link {link.get('name')!r}: {kind} mesh {filename!r} "
                            f"not found (relative to the URDF's folder, package folders: {where}); "
                            "pass package_dirs / --package-dir or fix the path"
                        )
