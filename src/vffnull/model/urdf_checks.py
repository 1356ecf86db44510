"""Checks on a URDF file before Pinocchio reads it (XML, size, base joint, meshes), and
Pinocchio's reading of it with its errors on one line.

Pinocchio's own errors on a bad URDF are terse (or a crash); these checks name the file, the
element and what is valid first. What is left to Pinocchio is read by :func:`read_urdf`: the
URDF parser's messages (urdfdom's ``Error:`` lines, which it writes straight to the process's
standard error) and coal's multi-line mesh errors become one line of a :class:`ModelError`.
"""

from __future__ import annotations

import contextlib
import os
import sys
import tempfile
import xml.etree.ElementTree as ET
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import TypeVar

import pinocchio as pin

from vffnull.errors import ModelError

__all__ = [
    "MAX_LINKS",
    "MAX_MOVING_JOINTS",
    "check_urdf",
    "read_urdf",
    "read_urdf_model",
    "resolve_mesh_path",
]

_T = TypeVar("_T")

_SUPPORTED_JOINTS = ("revolute", "continuous", "prismatic", "fixed")

MAX_LINKS = 1000
"""Most links (and joints) a URDF may have: Pinocchio's memory grows fast with the tree."""

MAX_MOVING_JOINTS = 200
"""Most moving (non-fixed) joints a URDF may have (example-robot-data's largest has 101)."""

# lines of coal's and Pinocchio's exception texts that locate the library's own source
_SOURCE_LINES = ("From file:", "in function:", "at line:", "at line ")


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
    _check_size(urdf, root)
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
    urdf: Path, package_dirs: Sequence[Path]
) -> tuple[pin.Model, pin.GeometryModel, pin.GeometryModel]:
    """Pinocchio's model of a URDF, and its collision and visual geometry.

    Args:
        urdf: The URDF file (checked by :func:`check_urdf` first).
        package_dirs: Folders where ``package://`` mesh paths are looked up.

    Raises:
        ModelError: Pinocchio or its URDF parser rejects the file; the message is one line
            (the parser's first complaint, or the library's message without its source lines).
    """
    dirs = [str(d) for d in package_dirs]

    def build() -> tuple[pin.Model, pin.GeometryModel, pin.GeometryModel]:
        model = pin.buildModelFromUrdf(str(urdf))
        collision = pin.buildGeomFromUrdf(model, str(urdf), pin.COLLISION, package_dirs=dirs)
        visual = pin.buildGeomFromUrdf(model, str(urdf), pin.VISUAL, package_dirs=dirs)
        return model, collision, visual

    return _quietly(urdf, build)


def read_urdf_model(urdf: Path) -> pin.Model:
    """Pinocchio's model of a URDF, without geometry (errors as in :func:`read_urdf`)."""
    return _quietly(urdf, lambda: pin.buildModelFromUrdf(str(urdf)))


def _quietly(urdf: Path, build: Callable[[], _T]) -> _T:
    """Run ``build`` with the parser's output captured; its errors as one-line ModelErrors."""
    failure: Exception | None = None
    with _captured_fd2() as lines:
        try:
            built = build()
        except (RuntimeError, ValueError, OSError) as exc:
            failure = exc
    complaints = [_one_line(line) for line in lines if line.lstrip().startswith("Error:")]
    if failure is not None:
        detail = complaints[0] if complaints else _one_line(str(failure))
        raise ModelError(f"{urdf}: Pinocchio rejected this URDF: {detail}") from failure
    if complaints:
        raise ModelError(f"{urdf}: the URDF parser rejected part of this URDF: {complaints[0]}")
    return built
