"""The visual geometry of a URDF whose visual meshes are not all found.

A robot's visual meshes only draw it: control and the force field use the collision geometry.
When some visual mesh files cannot be found (example-robot-data's ``romeo_laas_small`` points
at absolute paths of another machine), the robot still loads: :func:`visual_geometry` builds
the visual model from the URDF's text without the ``<visual>`` elements whose mesh is missing
(the others' mesh paths made absolute, so that the text needs no folder of its own), and
every link then without a visual is drawn with its ``<collision>`` geometry, so that the
replay still shows the arm (romeo_laas_small keeps its collision shapes on links of their
own, which have no visual). :func:`missing_visuals_message` words the warning. A missing collision
mesh is still refused (see :func:`vffnull.model.urdf_checks.check_urdf`).
"""

from __future__ import annotations

import copy
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from pathlib import Path

import pinocchio as pin

from vffnull.model.description import MeshFile, resolve_mesh_path

__all__ = ["missing_visuals_message", "visual_geometry"]

#: missing meshes named in the warning before "and N more"
_NAMED = 3


def missing_visuals_message(
    urdf: Path, missing: Sequence[MeshFile], folders: Sequence[Path]
) -> str:
    """One line: which visual meshes were not found, where they were looked for, and what
    the robot is drawn without."""
    named = "; ".join(f"link {m.link!r}: {m.filename!r}" for m in missing[:_NAMED])
    more = f"; and {len(missing) - _NAMED} more" if len(missing) > _NAMED else ""
    where = ", ".join(str(p) for p in folders) or "none"
    return (
        f"{urdf}: {len(missing)} visual mesh(es) not found ({named}{more}; searched in: "
        f"{where}): the robot is drawn without them, its links that have no visual left by "
        "their collision geometry (control and the field use the collision geometry); pass "
        "--package-dir (robot.package_dirs in a scenario) or fix the paths"
    )


def visual_geometry(
    model: pin.Model, content: bytes, folders: Sequence[Path], package_dirs: Sequence[str]
) -> pin.GeometryModel:
    """Pinocchio's VISUAL geometry of the URDF text ``content``, leaving out the visuals whose
    mesh file is not found in ``folders``.

    Args:
        model: The URDF's Pinocchio model.
        content: The URDF's text.
        folders: The folders mesh paths are looked up in
            (:func:`vffnull.model.description.search_folders`).
        package_dirs: The folders Pinocchio is given (as for ``buildGeomFromUrdf``).
    """
    root = ET.fromstring(content)
    for link in root.iter("link"):
        for visual in list(link.findall("visual")):
            if not _absolute_meshes(visual, folders):
                link.remove(visual)
        if link.find("visual") is None:  # drawn by its collision geometry, if it has some
            for collision in link.findall("collision"):
                stand_in = copy.deepcopy(collision)
                stand_in.tag = "visual"
                if _absolute_meshes(stand_in, folders):
                    link.append(stand_in)
    text = ET.tostring(root, encoding="unicode")
    return pin.buildGeomFromUrdfString(model, text, pin.VISUAL, package_dirs=list(package_dirs))


def _absolute_meshes(element: ET.Element, folders: Sequence[Path]) -> bool:
    """Make the mesh path of a ``<visual>`` or ``<collision>`` absolute; False if its mesh is
    not found (True for a primitive)."""
    mesh = element.find("geometry/mesh")
    if mesh is None:
        return True
    path = resolve_mesh_path(mesh.get("filename", ""), folders)
    if path is None:
        return False
    mesh.set("filename", str(path))
    return True
