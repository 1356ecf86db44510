"""Atomic file writes: a file is either absent, its old content, or its whole new content.

:func:`write_atomic` writes into a new temporary file of the same folder (created with
``O_EXCL``, so a symlink planted under that name is never followed), flushes it to disk, then
renames it over the destination with :func:`os.replace`. The rename replaces a symlink that
sits at the destination; it never writes through it. If anything goes wrong on the way
(including a ``KeyboardInterrupt``), the temporary file is removed and the destination is left
as it was.

The temporary names are ``.<name>.<random>.tmp``: :data:`TEMP_SUFFIX` tells them apart.
"""

from __future__ import annotations

import contextlib
import hashlib
import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import BinaryIO

__all__ = ["TEMP_SUFFIX", "Content", "WrittenFile", "file_mode", "is_temp_name", "write_atomic"]

TEMP_SUFFIX = ".tmp"
"""The suffix of :func:`write_atomic`'s temporary files (their names also start with a dot)."""

Content = bytes | str | Callable[[BinaryIO], object]
"""What :func:`write_atomic` writes: bytes, a text (UTF-8), or a function writing a file."""


@dataclass(frozen=True)
class WrittenFile:
    """A file :func:`write_atomic` wrote.

    Attributes:
        path: Where it is.
        size: Its size [bytes].
        sha256: The SHA-256 of its content (hex).
    """

    path: Path
    size: int
    sha256: str


def file_mode() -> int:
    """The permission bits of a new regular file under the process's umask (0o666 & ~umask)."""
    mask = os.umask(0o022)
    os.umask(mask)
    return 0o666 & ~mask


def is_temp_name(name: str) -> bool:
    """Whether a file name is one of :func:`write_atomic`'s temporary names."""
    return name.startswith(".") and name.endswith(TEMP_SUFFIX) and name.count(".") >= 3


def _sha256(fd: int) -> str:
    digest = hashlib.sha256()
    os.lseek(fd, 0, os.SEEK_SET)
    while chunk := os.read(fd, 1 << 20):
        digest.update(chunk)
    return digest.hexdigest()


def write_atomic(path: str | os.PathLike[str], content: Content) -> WrittenFile:
    """Write a file atomically (see the module docstring).

    Args:
        path: The destination; its folder must exist.
        content: The bytes, a text (written as UTF-8), or a function that writes the content
            into the binary file object it is given (e.g. ``lambda f: np.savez(f, ...)``).

    Returns:
        The file written, with its size and hash.

    Raises:
        OSError: The folder is missing or not writable, the disk is full, ...; the
            destination is then untouched.
    """
    dest = Path(path)
    fd, tmp = _temp_file(dest)
    try:
        with os.fdopen(fd, "w+b") as f:
            if isinstance(content, str):
                f.write(content.encode("utf-8"))
            elif isinstance(content, bytes):
                f.write(content)
            else:
                content(f)
            f.flush()
            os.fsync(f.fileno())
            size = os.fstat(f.fileno()).st_size
            digest = _sha256(f.fileno())
        os.chmod(tmp, file_mode())
        os.replace(tmp, dest)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
    return WrittenFile(dest, size, digest)


def _temp_file(dest: Path) -> tuple[int, str]:
    """A new file ``.<name>.<random>.tmp`` beside ``dest``, opened for reading and writing."""
    import tempfile

    return tempfile.mkstemp(prefix=f".{dest.name}.", suffix=TEMP_SUFFIX, dir=dest.parent)
