"""A digest of the files a robot is built from: its URDF and every mesh file the URDF names.

A sweep's resume compares it (:mod:`vffnull.app.sweep.folder`): a run computed before the URDF
or one of its meshes was edited is not one of this sweep's runs. The mesh paths are those
yourdfpy reads and Pinocchio's rule resolves (:func:`~vffnull.model.urdf_checks.check_urdf`);
a mesh that cannot be found enters by its name as written.
"""

from __future__ import annotations

import hashlib
import os
from collections.abc import Sequence

from vffnull.model.robot import resolve_urdf
from vffnull.model.urdf_checks import check_urdf

__all__ = ["compute_robot_digest"]


def compute_robot_digest(
    source: str | os.PathLike[str], package_dirs: Sequence[str | os.PathLike[str]] = ()
) -> str:
    """SHA-256 over a robot's URDF and its mesh files, each with its name (hex).

    Args:
        source: A URDF path or a robot name (as :func:`~vffnull.model.load_robot` takes).
        package_dirs: Extra folders for ``package://`` mesh paths (searched first).

    Raises:
        ModelError: An unknown robot, or a URDF that cannot be read (as ``load_robot``).
    """
    path, dirs = resolve_urdf(source, package_dirs)
    description = check_urdf(path, dirs, warn=False)
    digest = hashlib.sha256(path.read_bytes())
    files = {m.filename: m.path for m in description.meshes}
    for name in sorted(files):
        found = files[name]
        digest.update(b"\0" + name.encode("utf-8", "surrogateescape") + b"\0")
        if found is not None:
            try:
                digest.update(found.read_bytes())
            except OSError:  # (unreadable: its name stands for it)
                digest.update(b"unreadable")
    return digest.hexdigest()
