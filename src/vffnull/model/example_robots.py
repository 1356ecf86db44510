"""Find the URDFs that example-robot-data ships.

example-robot-data 6.x installs data only (no Python loader): its URDFs live in an installed
``share/example-robot-data/robots`` folder. A robot's *name* is the stem of a URDF file anywhere
below that folder (``panda`` is ``panda.urdf``, ``ur5_robot`` is ``ur5_robot.urdf``).
"""

from __future__ import annotations

import difflib
import functools
import importlib.metadata
from pathlib import Path
from typing import NamedTuple

from vffnull.errors import ModelError

__all__ = ["ExampleRobot", "example_robot_names", "find_example_robot", "robots_folder"]

_DIST = "example-robot-data"


class ExampleRobot(NamedTuple):
    """A URDF of example-robot-data.

    Attributes:
        name: The robot's name (the URDF's stem).
        urdf: Absolute path of the URDF file.
        package_dir: The ``share`` folder that resolves its ``package://example-robot-data/``
            mesh paths.
    """

    name: str
    urdf: Path
    package_dir: Path


@functools.cache
def robots_folder() -> Path:
    """The installed ``share/example-robot-data/robots`` folder.

    Raises:
        ModelError: example-robot-data is not installed or has no robots folder.
    """
    try:
        dist = importlib.metadata.distribution(_DIST)
    except importlib.metadata.PackageNotFoundError as exc:
        raise ModelError(
            f"the package {_DIST} is not installed; install it with `pip install {_DIST}` "
            "or give a URDF path instead of a robot name"
        ) from exc
    for entry in dist.files or ():
        parts = entry.parts
        if len(parts) >= 3 and parts[-1].endswith(".urdf") and _DIST in parts:
            i = parts.index(_DIST)
            if i + 1 < len(parts) and parts[i + 1] == "robots":
                return Path(str(dist.locate_file(Path(*parts[: i + 2])))).resolve()
    raise ModelError(f"{_DIST} is installed but no share/{_DIST}/robots folder was found in it")


@functools.cache
def _index() -> dict[str, Path]:
    index: dict[str, Path] = {}
    for urdf in sorted(robots_folder().rglob("*.urdf")):
        index.setdefault(urdf.stem, urdf)
    return index


def example_robot_names() -> list[str]:
    """All robot names that example-robot-data ships, sorted."""
    return sorted(_index())


def find_example_robot(name: str) -> ExampleRobot:
    """Resolve a robot name of example-robot-data to its URDF.

    Args:
        name: The stem of a URDF file of example-robot-data, e.g. ``"panda"``.

    Returns:
        The robot's URDF path and the package folder for its meshes.

    Raises:
        ModelError: No URDF has that stem; the message lists close candidates.
    """
    index = _index()
    if name not in index:
        close = difflib.get_close_matches(name, list(index), n=6, cutoff=0.5)
        hint = f"close names: {', '.join(close)}" if close else "run `vffnull inspect --list`"
        raise ModelError(f"example-robot-data ships no robot named {name!r}; {hint}")
    return ExampleRobot(name, index[name], robots_folder().parent.parent)
