"""The output folder of a run: checked before simulating, written as one set, summary last.

A run's outputs form a *set*: ``timeseries.npz``, ``figures/*.png``, ``replay.html`` and,
written last, ``summary.json``, which lists the files of the set (``files``) and the size and
SHA-256 of each other file (``manifest``). A folder holds a complete set exactly when it has a
``summary.json`` and every file of its manifest has that size and hash.

:class:`OutputFolder` keeps these promises:

* the folder is checked (and created) before the simulation starts: a path that is a file, a
  symlink to nothing, under ``/proc`` or ``/sys``, too long, or in a folder that cannot be
  written raises :class:`OutputError` at once;
* every file is written atomically (:func:`vffnull.viz.files.write_atomic`): never half a
  file, and never through a symlink that sits in the folder (the link itself is replaced);
* a second run into the same folder first removes exactly the files that the previous
  summary lists (the summary first, so the folder never looks like a complete old set), then
  writes its own; other files in the folder are left alone. A ``summary.json`` that vffnull
  did not write (no ``versions.vffnull``), or a listed file edited since (not its manifest's
  size and hash), makes the folder refused: nothing is removed;
* a folder is written by one run at a time (an advisory lock on the folder);
* if the writing fails or is aborted, the files of the new set written so far are removed:
  the folder then holds no set at all rather than a partial one.
"""

from __future__ import annotations

import contextlib
import fcntl
import json
import logging
import os
from pathlib import Path
from typing import Any

from vffnull.app.folders import (
    OutputError,
    check_folder_path,
    create_folder,
    probe_folder,
    reason,
    remove_folders,
)
from vffnull.app.previous_set import (
    SUMMARY_NAME,
    changed_files,
    inside,
    listed_files,
    real_folders,
)
from vffnull.viz.files import Content, WrittenFile, is_temp_name, write_atomic

__all__ = ["SUMMARY_NAME", "OutputError", "OutputFolder", "listed_files"]  # (re-exported)

_LOG = logging.getLogger(__name__)


_OUTPUT_DIRS = ("figures",)


def _is_ours(name: str) -> bool:
    """Whether ``<name>`` of a temporary ``.<name>.<random>.tmp`` is a file vffnull writes."""
    return name.startswith((f"{SUMMARY_NAME}.", "timeseries.npz.", "replay.html.", "vffnull-")) or (
        ".png." in name
    )


class OutputFolder:
    """The folder a run writes its outputs into (see the module docstring).

    The constructor checks the folder, creates it if missing and locks it; :meth:`close`
    releases it. Use it as a context manager.

    Args:
        path: The folder (``--out``).

    Raises:
        OutputError: The folder cannot take the outputs (the message says why).
    """

    def __init__(self, path: str | os.PathLike[str]) -> None:
        check_folder_path(path)  # (the name as given: Path("") would be the current folder)
        self.path = Path(path)
        self.created: list[Path] = []
        self.written: list[WrittenFile] = []
        self._fd: int | None = None
        self._previous_summary: dict[str, Any] | None = None
        self._create()
        self._lock()
        try:
            self.previous = self._read_previous()
            self._check_entries()
            self._probe()
        except BaseException:
            self.close()
            raise

    # -- checks before the run ---------------------------------------------------------------

    def _fail(self, reason: str) -> OutputError:
        return OutputError(f"--out {self.path}: {reason}", path=self.path)

    def _create(self) -> None:
        self.created = create_folder(self.path)

    def _lock(self) -> None:
        try:
            self._fd = os.open(self.path, os.O_RDONLY | os.O_DIRECTORY)
        except OSError as exc:
            raise self._fail(f"cannot open the folder: {reason(exc)}") from None
        try:
            fcntl.flock(self._fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            self.close()
            raise self._fail("another vffnull run is writing into this folder") from None

    def _read_previous(self) -> list[str]:
        """The files of the set already in the folder (empty if there is none)."""
        summary = self.path / SUMMARY_NAME
        if summary.is_symlink() or not summary.exists():
            return []  # a symlink is replaced, never read through
        if not summary.is_file():
            raise self._fail(f"{SUMMARY_NAME} there is not a file")
        try:
            data = json.loads(summary.read_text(encoding="utf-8"))
        except (OSError, UnicodeDecodeError, ValueError, RecursionError):
            data = None
        names = listed_files(data)
        if names is None:
            raise self._fail(
                f"it holds a {SUMMARY_NAME} that vffnull did not write; choose another folder "
                "or remove that file"
            )
        names = [n for n in names if inside(n) and n != SUMMARY_NAME]
        self._previous_summary = data
        changed = changed_files(self.path, data, names)
        if changed:
            raise self._fail(
                f"the previous run's {', '.join(changed)} changed since vffnull wrote "
                f"{'it' if len(changed) == 1 else 'them'} (not the size and SHA-256 of "
                f"{SUMMARY_NAME}'s manifest); a new run would replace the set: move "
                f"{'that file' if len(changed) == 1 else 'those files'} away or choose another "
                "folder"
            )
        return names

    def _check_entries(self) -> None:
        for name in _OUTPUT_DIRS:
            entry = self.path / name
            if entry.exists() and not entry.is_symlink() and not entry.is_dir():
                raise self._fail(f"{name} there is a file; vffnull writes a folder of that name")

    def _probe(self) -> None:
        probe_folder(self.path)

    # -- writing the set --------------------------------------------------------------------

    def clear_previous(self) -> None:
        """Remove the previous set: its summary first, then exactly the files it listed.

        A listed file edited during the run (its hash was checked when the folder was opened)
        is not removed: it is renamed ``<name>.edited`` (``.edited-2``, ...) and a warning
        says so.
        """
        if self.previous and self._previous_summary is not None:
            for name in changed_files(self.path, self._previous_summary, self.previous):
                self._keep_aside(name)
        for name in (SUMMARY_NAME, *self.previous):
            entry = self.path / name
            if not real_folders(self.path, name):
                continue  # never reach through a symlinked folder
            if entry.is_symlink() or entry.is_file():
                try:
                    entry.unlink()
                except FileNotFoundError:
                    pass
                except OSError as exc:
                    raise OutputError(
                        f"{entry}: cannot remove the previous run's file: {reason(exc)}",
                        path=entry,
                    ) from None
        self.previous = []
        self._remove_stale_temps()
        for name in _OUTPUT_DIRS:
            entry = self.path / name
            if entry.is_dir() and not entry.is_symlink():
                with contextlib.suppress(OSError):
                    entry.rmdir()  # only if empty

    def _keep_aside(self, name: str) -> None:
        """Rename the edited file ``name`` out of the set's way, and say so."""
        entry = self.path / name
        for k in range(1, 1000):
            aside = entry.with_name(f"{entry.name}.edited" + (f"-{k}" if k > 1 else ""))
            if not aside.exists() and not aside.is_symlink():
                break
        try:
            os.rename(entry, aside)
        except OSError as exc:
            raise OutputError(
                f"{entry}: changed during the run and cannot be kept aside: {reason(exc)}",
                path=entry,
            ) from None
        self.previous = [n for n in self.previous if n != name]
        _LOG.warning("%s changed during the run: kept as %s", entry, aside.name)

    def _remove_stale_temps(self) -> None:
        """Remove the temporary files of a writer that was killed (SIGKILL, power loss)."""
        folders = [self.path] + [
            self.path / d
            for d in _OUTPUT_DIRS
            if (self.path / d).is_dir() and not (self.path / d).is_symlink()
        ]
        for folder in folders:
            for entry in folder.iterdir():
                if is_temp_name(entry.name) and _is_ours(entry.name[1:]):
                    with contextlib.suppress(OSError):
                        entry.unlink()

    def write(self, name: str, content: Content) -> WrittenFile:
        """Write one file of the set atomically (``name`` relative, e.g. ``figures/a.png``).

        Raises:
            OutputError: It could not be written (the message names the file).
        """
        dest = self.path / name
        try:
            self._folder_for(dest)
            done = write_atomic(dest, content)
        except OSError as exc:
            raise OutputError(f"{dest}: cannot write: {reason(exc)}", path=dest) from None
        self.written.append(done)
        return done

    def _folder_for(self, dest: Path) -> None:
        folder = dest.parent
        if folder == self.path:
            return
        if folder.is_symlink():
            folder.unlink()  # a link in the output folder is replaced, its target untouched
        folder.mkdir(exist_ok=True)

    def finish(self, summary: dict[str, Any]) -> WrittenFile:
        """Write ``summary.json`` last; strict JSON (no NaN or inf).

        It gets two keys: ``files``, the set's files (relative paths, ``summary.json`` first, as
        in earlier versions), and ``manifest``, each other file's size and SHA-256
        (``{"timeseries.npz": {"bytes": ..., "sha256": ...}, ...}``).

        Raises:
            OutputError: It could not be written, or a figure of the summary is not finite
                (a bug: every figure that may not exist is None).
        """
        names = [done.path.relative_to(self.path).as_posix() for done in self.written]
        summary["files"] = [SUMMARY_NAME, *names]
        summary["manifest"] = {
            name: {"bytes": done.size, "sha256": done.sha256}
            for name, done in zip(names, self.written, strict=True)
        }
        try:
            text = json.dumps(summary, indent=2, allow_nan=False) + "\n"
        except ValueError as exc:
            raise OutputError(f"{SUMMARY_NAME}: {exc}", path=self.path / SUMMARY_NAME) from exc
        return self.write(SUMMARY_NAME, text)

    def abandon(self) -> None:
        """Remove the files of the new set written so far (after a failure or an abort)."""
        for done in reversed(self.written):
            with contextlib.suppress(OSError):
                done.path.unlink()
        self.written = []
        for name in _OUTPUT_DIRS:
            with contextlib.suppress(OSError):
                (self.path / name).rmdir()

    def remove_if_unused(self) -> None:
        """Remove the folders this object created if nothing was written into them."""
        if not self.written:
            remove_folders(self.created)
            self.created = []

    def close(self) -> None:
        """Release the folder's lock."""
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None

    def __enter__(self) -> OutputFolder:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
