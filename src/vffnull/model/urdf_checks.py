"""Checks on a URDF file before Pinocchio reads it (XML, size, joints, mimic joints, meshes),
and Pinocchio's reading of it with its errors on one line.

Pinocchio's own errors on a bad URDF are terse (or a crash); these checks name the file, the
element and what is valid first. The XML is parsed strictly here (ElementTree: well-formed,
a ``<robot>`` root, its size), then by yourdfpy for its contents
(:mod:`vffnull.model.description`: joints, ``<mimic>``, meshes resolved as Pinocchio resolves
them). What is left to Pinocchio is read by :func:`read_urdf` with descriptor 2 redirected:
the URDF parser's messages (urdfdom's ``Error:`` lines, which it writes straight to the
process's standard error, before any exception) never reach the terminal, the first becomes
the message of the :class:`ModelError`; a mesh file that coal cannot read becomes one line
naming the link, the mesh and the cause.
"""

from __future__ import annotations

import contextlib
import logging
import math
import os
import sys
import tempfile
import xml.etree.ElementTree as ET
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any, TypeVar

import pinocchio as pin

from vffnull.errors import ModelError
from vffnull.model.description import UrdfDescription, read_description, search_folders
from vffnull.model.visuals import missing_visuals_message, visual_geometry

_LOG = logging.getLogger("vffnull.model")

__all__ = [
    "MAX_LINKS",
    "MAX_MOVING_JOINTS",
    "check_urdf",
    "read_urdf",
    "read_urdf_model",
]

_T = TypeVar("_T")

_SUPPORTED_JOINTS = ("revolute", "continuous", "prismatic", "fixed")

MAX_LINKS = 1000
"""Most links (and joints) a URDF may have: Pinocchio's memory grows fast with the tree."""

MAX_MOVING_JOINTS = 200
"""Most moving (non-fixed) joints a URDF may have (example-robot-data's largest has 101)."""

# lines of coal's and Pinocchio's exception texts that locate the library's own source
_SOURCE_LINES = ("From file:", "in function:", "at line:", "at line ")


def _check_unique_names(urdf: Path, root: ET.Element) -> None:
    """Refuse two links or two joints of one name (parsers keep one of them, and their messages
    then blame another element)."""
    for tag in ("link", "joint"):
        seen: set[str] = set()
        for element in root.findall(tag):
            name = element.get("name")
            if name is None:
                continue
            if name in seen:
                raise ModelError(
                    f"{urdf}: two <{tag}> elements are named {name!r}; each {tag} needs a name "
                    "of its own"
                )
            seen.add(name)


def check_urdf(urdf: Path, package_dirs: Sequence[Path], *, warn: bool = True) -> UrdfDescription:
    """Validate what vffnull needs of a URDF before Pinocchio parses it.

    Args:
        urdf: The URDF file.
        package_dirs: Folders where mesh paths are looked up (Pinocchio's, see
            :mod:`vffnull.model.description`).
        warn: Log a warning for the visual meshes that cannot be found (the robot loads
            without them, see :mod:`vffnull.model.visuals`); False for a check that precedes
            the loading.

    Returns:
        What yourdfpy read of the file: joints, mimic joints, meshes and the folders searched.

    Raises:
        ModelError: The file is missing or unreadable, is not well-formed XML, has no
            ``<robot>`` root, names two links or two joints alike, has a floating or planar
            joint (vffnull controls fixed-base arms), a joint type vffnull does not control,
            or a collision mesh that cannot be found.
    """
    if not urdf.is_file():
        raise ModelError(f"{urdf}: no such URDF file")
    try:
        content = urdf.read_bytes()
        root = ET.fromstring(content)
    except ET.ParseError as exc:
        raise ModelError(f"{urdf}: malformed XML: {exc}") from exc
    except OSError as exc:
        raise ModelError(f"{urdf}: cannot read: {exc}") from exc
    if root.tag != "robot":
        raise ModelError(f"{urdf}: the root element is <{root.tag}>, a URDF's is <robot>")
    if root.find("link") is None:
        raise ModelError(
            f"{urdf}: the URDF defines no link: there is no robot to load (a URDF generated "
            "from xacro may have come out empty)"
        )
    _check_size(urdf, root)
    _check_unique_names(urdf, root)
    folders = search_folders(package_dirs)
    try:
        description = read_description(urdf, content, folders)
    except (KeyError, ValueError, TypeError, AttributeError) as exc:
        read_urdf_model(urdf)  # Pinocchio's message when it refuses the file too
        raise ModelError(f"{urdf}: cannot read this URDF: {_reading_error(exc)}") from exc
    links = set(description.links)
    for joint in description.urdf.robot.joints:
        for end, target in (("parent", joint.parent), ("child", joint.child)):
            if target not in links:
                raise ModelError(
                    f"{urdf}: joint {joint.name!r}: {end} link {target!r} is not a "
                    f"<link> of this URDF; links: {', '.join(sorted(links))}"
                )
    for name, kind in description.joint_types.items():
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
    for joint in description.urdf.robot.joints:
        _check_limits(urdf, joint)
    missing = [mesh for mesh in description.meshes if mesh.path is None]
    for mesh in missing:
        if mesh.kind == "collision":  # (a missing visual mesh only draws less: a warning)
            where = ", ".join(str(p) for p in folders) or "none"
            raise ModelError(
                f"{urdf}: link {mesh.link!r}: {mesh.kind} mesh {mesh.filename!r} not found "
                f"(searched in: {where}); pass --package-dir (robot.package_dirs in a scenario) "
                "or fix the path"
            )
    if missing and warn:
        _LOG.warning("%s", missing_visuals_message(urdf, missing, folders))
    return description


def _check_limits(urdf: Path, joint: Any) -> None:
    """Refuse a revolute or prismatic joint's <limit> that is not a range: lower above upper,
    or a bound, effort or velocity that is not a finite number (a negative effort or velocity
    too)."""
    limit = joint.limit
    if limit is None or joint.type not in ("revolute", "prismatic"):
        return
    where = f"{urdf}: joint {joint.name!r}: <limit>"
    values = {k: getattr(limit, k, None) for k in ("lower", "upper", "effort", "velocity")}
    for key, value in values.items():
        if value is not None and not math.isfinite(float(value)):
            raise ModelError(f"{where} {key}={value!r} is not a finite number")
        if key in ("effort", "velocity") and value is not None and float(value) < 0:
            raise ModelError(f"{where} {key}={value!r} is negative; give a value >= 0")
    lower, upper = values["lower"], values["upper"]
    if lower is not None and upper is not None and float(lower) > float(upper):
        raise ModelError(
            f"{where} lower={lower!r} is above upper={upper!r}; swap them (or make the joint "
            "continuous if it has no limits)"
        )


def _reading_error(exc: Exception) -> str:
    """yourdfpy's failure in words (a KeyError is a missing attribute)."""
    if isinstance(exc, KeyError):
        return f"an element lacks its required attribute {exc}"
    return str(exc) or type(exc).__name__


def _check_size(urdf: Path, root: ET.Element) -> None:
    n_links, joints = len(root.findall("link")), root.findall("joint")
    moving = sum(1 for j in joints if j.get("type") != "fixed")
    if max(n_links, len(joints)) > MAX_LINKS:
        raise ModelError(
            f"{urdf}: {n_links} links and {len(joints)} joints; vffnull reads URDFs of at most "
            f"{MAX_LINKS} links and joints"
        )
    if moving > MAX_MOVING_JOINTS:
        raise ModelError(
            f"{urdf}: {moving} moving joints; vffnull reads URDFs of at most "
            f"{MAX_MOVING_JOINTS} moving joints"
        )


@contextlib.contextmanager
def _captured_fd2() -> Iterator[list[str]]:
    """Capture what C++ libraries write on file descriptor 2 while the block runs.

    Yields a list that holds the captured lines once the block is done (it stays empty if
    descriptor 2 cannot be redirected).
    """
    lines: list[str] = []
    try:
        sys.stderr.flush()
        saved = os.dup(2)
    except (OSError, ValueError, AttributeError):
        yield lines
        return
    with tempfile.TemporaryFile() as tmp:
        os.dup2(tmp.fileno(), 2)
        try:
            yield lines
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            tmp.seek(0)
            lines.extend(tmp.read().decode("utf-8", "replace").splitlines())


def _one_line(text: str) -> str:
    """A library's message on one line, without the lines that locate its own source."""
    parts = []
    for line in text.splitlines():
        line = line.strip()
        if not line or line.startswith(_SOURCE_LINES):
            continue
        for prefix in ("message:", "Error:"):
            if line.startswith(prefix):
                line = line[len(prefix) :].strip()
        parts.append(line)
    return "; ".join(parts)


def read_urdf(
    urdf: Path, package_dirs: Sequence[Path], description: UrdfDescription | None = None
) -> tuple[pin.Model, pin.GeometryModel, pin.GeometryModel]:
    """Pinocchio's model of a URDF, and its collision and visual geometry.

    Args:
        urdf: The URDF file (checked by :func:`check_urdf` first).
        package_dirs: Folders where mesh paths are looked up.
        description: What :func:`check_urdf` returned, to name the link of a mesh file that
            coal cannot read.

    Raises:
        ModelError: Pinocchio or its URDF parser rejects the file, or coal cannot read a mesh
            file; the message is one line (the parser's first complaint, the link, mesh and
            cause of a mesh, or the library's message without its source lines).
    """
    dirs = [str(d) for d in package_dirs]
    model = _quietly(urdf, lambda: pin.buildModelFromUrdf(str(urdf)))
    # visuals whose mesh is missing are left out (check_urdf warned of them): the folders it
    # searched, when some are
    partial = (
        description.folders
        if description is not None
        and any(m.path is None and m.kind == "visual" for m in description.meshes)
        else None
    )
    geometry = []
    for kind, word in ((pin.COLLISION, "collision"), (pin.VISUAL, "visual")):

        def build(kind: pin.GeometryType = kind) -> pin.GeometryModel:
            if kind == pin.VISUAL and partial is not None:
                return visual_geometry(model, urdf.read_bytes(), partial, dirs)
            return pin.buildGeomFromUrdf(model, str(urdf), kind, package_dirs=dirs)

        geometry.append(_quietly(urdf, build, _MeshNamer(urdf, description, word)))
    return model, geometry[0], geometry[1]


def read_urdf_model(urdf: Path) -> pin.Model:
    """Pinocchio's model of a URDF, without geometry (errors as in :func:`read_urdf`)."""
    return _quietly(urdf, lambda: pin.buildModelFromUrdf(str(urdf)))


class _MeshNamer:
    """Turns coal's "Could not load resource" failure into a line naming the link and mesh."""

    _PREFIX = "Could not load resource "
    _HINT = "Hint: the mesh directory may be wrong."

    def __init__(self, urdf: Path, description: UrdfDescription | None, kind: str) -> None:
        self.urdf, self.description, self.kind = urdf, description, kind

    def __call__(self, text: str) -> str | None:
        lines = [line.strip() for line in text.splitlines()]
        lines = [line.removeprefix("message:").strip() for line in lines]
        found = [k for k, line in enumerate(lines) if line.startswith(self._PREFIX)]
        if not found:
            return None
        path = lines[found[0]][len(self._PREFIX) :].strip()
        cause = "; ".join(
            line.rstrip(".") for line in lines[found[0] + 1 :] if line and line != self._HINT
        )
        meshes = self.description.meshes_at(path) if self.description is not None else []
        meshes = [m for m in meshes if m.kind == self.kind] or meshes
        if meshes:
            links = ", ".join(dict.fromkeys(repr(m.link) for m in meshes))
            what = f"link {links}: {meshes[0].kind} mesh {meshes[0].filename!r} ({path})"
        else:
            what = f"{self.kind} mesh {path}"
        return f"{self.urdf}: {what} cannot be read: {cause or 'coal gives no reason'}"


def _quietly(
    urdf: Path, build: Callable[[], _T], explain: Callable[[str], str | None] | None = None
) -> _T:
    """Run ``build`` with the parser's output captured; its errors as one-line ModelErrors
    (``explain`` may word a failure's text first)."""
    failure: Exception | None = None
    with _captured_fd2() as lines:
        try:
            built = build()
        except (RuntimeError, ValueError, OSError) as exc:
            failure = exc
    complaints = [_one_line(line) for line in lines if line.lstrip().startswith("Error:")]
    if failure is not None:
        worded = explain(str(failure)) if explain is not None else None
        if worded is not None:
            raise ModelError(worded) from failure
        detail = complaints[0] if complaints else _one_line(str(failure))
        raise ModelError(f"{urdf}: Pinocchio rejected this URDF: {detail}") from failure
    if complaints:
        raise ModelError(f"{urdf}: the URDF parser rejected part of this URDF: {complaints[0]}")
    return built
