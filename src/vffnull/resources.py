"""The scenarios and robots that ship with vffnull, found through :mod:`importlib.resources`.

The repository keeps them at its top level (``scenarios/``, ``robots/``); the package sees
them as ``vffnull/_data/scenarios`` and ``vffnull/_data/robots``: two links in the source tree
(``src/vffnull/_data/*``, pointing at the top-level folders) that the wheel's build copies as
package data. So the editable install of a checkout and an installed wheel find them through
the same functions, and a shipped scenario's ``../robots/planar_4dof.urdf`` resolves inside
either. A shipped file is named by its stem: ``paper_case1`` is ``scenarios/paper_case1.toml``,
``planar_4dof`` is ``robots/planar_4dof.urdf``.
"""

from __future__ import annotations

import difflib
import importlib.resources
import os
import tomllib
from pathlib import Path
from typing import NamedTuple
from xml.etree import ElementTree

from vffnull.errors import VffnullError

__all__ = [
    "Shipped",
    "ShippedFile",
    "compute_shipped",
    "find_scenario_file",
    "find_shipped_robot",
    "find_shipped_scenario",
    "shipped_robot_names",
    "shipped_robots_folder",
    "shipped_scenarios_folder",
    "unknown_scenario_hint",
]


class ShippedFile(NamedTuple):
    """One shipped scenario, sweep or robot file.

    Attributes:
        name: The file's stem, by which the command line takes it (``paper_case1``).
        path: Its absolute path.
        description: The file's one-line ``description`` (a scenario's), what a sweep file
            sweeps (``sweep of paper_case1.toml``), a robot's count of moving joints, or ``""``.
    """

    name: str
    path: Path
    description: str


class Shipped(NamedTuple):
    """Everything that ships, each sorted by name.

    Attributes:
        scenarios: The scenario files (``vffnull run NAME``).
        sweeps: The sweep files (``vffnull sweep NAME``).
        robots: The robot URDFs (``vffnull inspect NAME``, ``robot.example_robot = NAME``).
    """

    scenarios: tuple[ShippedFile, ...]
    sweeps: tuple[ShippedFile, ...]
    robots: tuple[ShippedFile, ...]


def _data_folder(kind: str) -> Path:
    root = importlib.resources.files("vffnull") / "_data" / kind
    if not isinstance(root, Path) or not root.is_dir():
        raise VffnullError(
            f"vffnull's shipped {kind}/ folder is missing from its installation (looked for "
            f"{root}); reinstall vffnull from a wheel or a checkout"
        )
    return root.resolve()


def shipped_scenarios_folder() -> Path:
    """The folder of the shipped scenario and sweep files (``*.toml``).

    Raises:
        VffnullError: The installation has no such folder (a broken install).
    """
    return _data_folder("scenarios")


def shipped_robots_folder() -> Path:
    """The folder of the shipped robot URDFs (``*.urdf``).

    Raises:
        VffnullError: The installation has no such folder (a broken install).
    """
    return _data_folder("robots")


def _find(folder: Path, name: str, suffix: str) -> Path | None:
    if not name or "/" in name or "\\" in name or name in (".", ".."):
        return None
    stem = name[: -len(suffix)] if name.endswith(suffix) else name
    path = folder / f"{stem}{suffix}"
    return path if path.is_file() else None


def find_shipped_scenario(name: str) -> Path | None:
    """The shipped scenario or sweep file of a name (``paper_case1`` or ``paper_case1.toml``).

    Returns:
        The file's absolute path, or None when nothing of that name ships (a name holding a
        path separator never matches).
    """
    return _find(shipped_scenarios_folder(), name, ".toml")


def find_scenario_file(path: str | os.PathLike[str]) -> tuple[Path, str | None]:
    """The scenario or sweep file that an argument names.

    The path itself if it exists; else, for a bare name (no folder, no suffix), ``NAME.toml``
    in the current folder, then the shipped file of that name (:func:`find_shipped_scenario`);
    else the path as given (the caller says it is not found).

    Returns:
        The file, and a note when a local ``NAME.toml`` is taken although a shipped file has
        that name (else None).
    """
    file = Path(path)
    if file.exists():
        return file, None
    text = os.fspath(path)
    bare = file.name == text and not file.suffix
    local = Path(f"{text}.toml") if bare else None
    shipped = find_shipped_scenario(str(text))
    if local is not None and local.is_file():
        note = None
        if shipped is not None:
            note = (
                f"{text}: running ./{local} of the current folder, not the shipped file of that "
                f"name ({shipped})"
            )
        return local, note
    return (shipped or file), None


def find_shipped_robot(name: str) -> Path | None:
    """The shipped URDF of a robot name (``planar_4dof`` or ``planar_4dof.urdf``), or None
    when none ships."""
    return _find(shipped_robots_folder(), name, ".urdf")


def shipped_robot_names() -> list[str]:
    """The names of the shipped robots (their URDF files' stems), sorted; [] if the
    installation lacks them."""
    try:
        return sorted(p.stem for p in shipped_robots_folder().glob("*.urdf"))
    except VffnullError:
        return []


def _describe(path: Path) -> tuple[str, str]:
    """The kind (``scenario`` / ``sweep``) and the one-line description of a shipped file."""
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError):
        return "scenario", ""
    if "scenario" in data and "robot" not in data:
        return "sweep", f"sweep of {data['scenario']}"
    description = data.get("description", "")
    return "scenario", description.splitlines()[0] if isinstance(description, str) else ""


def _describe_robot(path: Path) -> str:
    """``"4 moving joints"``: what a shipped URDF holds, or ``""`` if it cannot be parsed."""
    try:
        root = ElementTree.parse(path).getroot()
    except (OSError, ElementTree.ParseError):
        return ""
    moving = [j for j in root.iter("joint") if j.get("type") not in (None, "fixed")]
    return f"{len(moving)} moving joints"


def compute_shipped() -> Shipped:
    """The shipped scenarios, sweeps and robots, each with its description.

    Raises:
        VffnullError: The installation lacks the shipped folders.
    """
    scenarios: list[ShippedFile] = []
    sweeps: list[ShippedFile] = []
    for path in sorted(shipped_scenarios_folder().glob("*.toml")):
        kind, description = _describe(path)
        (sweeps if kind == "sweep" else scenarios).append(ShippedFile(path.stem, path, description))
    robots = tuple(
        ShippedFile(p.stem, p, _describe_robot(p))
        for p in sorted(shipped_robots_folder().glob("*.urdf"))
    )
    return Shipped(tuple(scenarios), tuple(sweeps), robots)


def unknown_scenario_hint(name: str) -> str:
    """What to say of a scenario name that is neither a file nor a shipped scenario.

    Returns:
        ``"close names: ..."`` for close shipped names, else the list of shipped scenarios.
    """
    try:
        names = [f.name for f in compute_shipped().scenarios]
    except VffnullError:
        return "no shipped scenarios were found"
    close = difflib.get_close_matches(Path(name).stem, names, n=4, cutoff=0.6)
    if close:
        return f"close shipped names: {', '.join(close)}"
    return f"shipped scenarios: {', '.join(names)} (see `vffnull scenarios`)"
