"""Output folders: the checks that a path can be one, and creating it (``--out``).

The run's :class:`~vffnull.app.outputs.OutputFolder`, a sweep's folder and a survey's folder
all start with :func:`prepare_folder` (or its parts), so that a bad ``--out`` (a file, a path
under a file, under /proc, a symlink to nothing, a name too long, a folder that takes no files)
is one line naming it and the reason, before any run, with nothing left behind.
"""

from __future__ import annotations

import contextlib
import errno
import os
import tempfile
from pathlib import Path

from vffnull.errors import VffnullError

__all__ = [
    "OutputError",
    "check_folder_path",
    "create_folder",
    "prepare_folder",
    "probe_folder",
    "reason",
    "remove_folders",
]

_PSEUDO_FILESYSTEMS = ("/proc", "/sys")
_REASONS = {
    errno.ENAMETOOLONG: "the name is too long",
    errno.ENOTDIR: "a part of the path is a file, not a folder",
    errno.EACCES: "permission denied",
    errno.EPERM: "operation not permitted (immutable or protected folder?)",
    errno.EROFS: "read-only file system",
    errno.ENOSPC: "no space left on the device",
    errno.EDQUOT: "disk quota exceeded",
    errno.ELOOP: "too many levels of symbolic links",
    errno.EEXIST: "a part of the path is a symlink to nothing or a file",
}


class OutputError(VffnullError):
    """An output folder that cannot take a run's outputs, or a file that could not be written.

    Attributes:
        path: The folder or file at fault.
    """

    def __init__(self, message: str, *, path: str | os.PathLike[str]) -> None:
        super().__init__(message)
        self.path = Path(path)


def reason(exc: OSError) -> str:
    """The words for an OS error (its errno's, else its own)."""
    return _REASONS.get(exc.errno or 0, exc.strerror or type(exc).__name__)


def _folder_error(path: Path, why: str, flag: str) -> OutputError:
    return OutputError(f"{flag} {path}: {why}", path=path)


def check_folder_path(path: str | os.PathLike[str], flag: str = "--out") -> None:
    """Refuse a name that cannot be an output folder: empty, with a NUL character, a symlink to
    nothing, an existing file, under /proc or /sys, the file system's root, or a path the
    system cannot resolve.

    Raises:
        OutputError: The message starts with ``flag`` and the path, and says why.
    """
    text = os.fspath(path)
    if not str(text).strip():
        raise OutputError(f"{flag} '': the folder name is empty", path=".")
    folder = Path(path)
    if "\0" in str(folder):
        raise _folder_error(folder, "the folder name holds a NUL character", flag)
    try:
        if folder.is_symlink() and not folder.exists():
            raise _folder_error(folder, "is a symlink to nothing", flag)
        if folder.exists() and not folder.is_dir():
            raise _folder_error(folder, "exists and is not a folder", flag)
        resolved = folder.resolve()
    except OSError as exc:
        raise _folder_error(folder, reason(exc), flag) from None
    for top in _PSEUDO_FILESYSTEMS:
        if resolved == Path(top) or Path(top) in resolved.parents:
            raise _folder_error(folder, f"is under {top}, which holds no files", flag)
    if resolved == Path(resolved.anchor):
        raise _folder_error(
            folder, "is the file system's root: give a folder of its own, such as out/run", flag
        )


def create_folder(path: str | os.PathLike[str], flag: str = "--out") -> list[Path]:
    """Create ``path`` and its missing parents; returns the folders created, outermost first
    (none are left if it fails).

    Raises:
        OutputError: It cannot be created (the message says why).
    """
    folder = Path(path)
    missing = []
    probe = folder
    try:
        while not os.path.lexists(probe) and probe != probe.parent:
            missing.append(probe)
            probe = probe.parent
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        remove_folders(list(reversed(missing)))
        raise _folder_error(folder, f"cannot create the folder: {reason(exc)}", flag) from None
    return list(reversed(missing))


def remove_folders(created: list[Path]) -> None:
    """Remove the folders ``created`` (outermost first) that are empty, innermost first."""
    for folder in reversed(created):
        with contextlib.suppress(OSError):
            folder.rmdir()


def probe_folder(path: str | os.PathLike[str], flag: str = "--out") -> None:
    """Create and remove a file in ``path``: the folder takes files (root ignores the mode
    bits, so the permissions alone do not tell).

    Raises:
        OutputError: It does not (the message says why).
    """
    try:
        fd, name = tempfile.mkstemp(prefix=".vffnull-probe.", suffix=".tmp", dir=path)
        os.close(fd)
        os.unlink(name)
    except OSError as exc:
        raise _folder_error(
            Path(path), f"cannot write into the folder: {reason(exc)}", flag
        ) from None


def prepare_folder(path: str | os.PathLike[str], flag: str = "--out") -> list[Path]:
    """:func:`check_folder_path`, :func:`create_folder` and :func:`probe_folder` in turn (the
    checks of a sweep's or a survey's output folder); returns the folders created.

    Raises:
        OutputError: The folder cannot take files (nothing created is left then).
    """
    check_folder_path(path, flag)
    created = create_folder(path, flag)
    try:
        probe_folder(path, flag)
    except OutputError:
        remove_folders(created)
        raise
    return created
