"""The previous output set in a folder: is its ``summary.json`` vffnull's, which files does it
list, and which of them were edited since (see :mod:`vffnull.app.outputs`)."""

from __future__ import annotations

import hashlib
from pathlib import Path, PurePosixPath
from typing import Any

__all__ = ["SUMMARY_NAME", "changed_files", "inside", "listed_files", "real_folders"]

SUMMARY_NAME = "summary.json"
"""The file that completes a set and lists its other files."""


def listed_files(summary: Any) -> list[str] | None:
    """The files a vffnull summary lists in its ``files`` key (relative paths, ``summary.json``
    included), or None if it is not a vffnull summary: one has a ``status``, the vffnull
    version that wrote it (``versions.vffnull``), ``files`` and, if it has a ``manifest``
    (every version since it was added), an entry there for each listed file."""
    if not isinstance(summary, dict) or "status" not in summary:
        return None
    versions, manifest = summary.get("versions"), summary.get("manifest", {})
    if not isinstance(versions, dict) or not isinstance(versions.get("vffnull"), str):
        return None
    files = summary.get("files")
    if not isinstance(files, list) or not all(isinstance(name, str) for name in files):
        return None
    if not isinstance(manifest, dict) or (
        "manifest" in summary
        and any(not isinstance(manifest.get(n), dict) for n in files if n != SUMMARY_NAME)
    ):
        return None
    return list(files)


def changed_files(folder: Path, summary: dict[str, Any], names: list[str]) -> list[str]:
    """Of ``names`` (files of the set ``summary`` lists), those that are in ``folder`` but no
    longer have the size and SHA-256 of its manifest: edited since vffnull wrote them. Files
    reached through a symlinked folder are left out (they are never removed either)."""
    changed = []
    manifest = summary.get("manifest", {})
    for name in names:
        entry = folder / name
        if entry.is_symlink() or not entry.is_file() or name not in manifest:
            continue  # gone, a link (replaced, never read through), or no hash to check
        if not real_folders(folder, name):
            continue
        expected = manifest[name]
        try:
            if entry.stat().st_size != expected.get("bytes"):
                changed.append(name)
                continue
            digest = hashlib.sha256()
            with entry.open("rb") as f:
                for block in iter(lambda: f.read(1 << 20), b""):
                    digest.update(block)
        except OSError:
            changed.append(name)
            continue
        if digest.hexdigest() != expected.get("sha256"):
            changed.append(name)
    return changed


def real_folders(folder: Path, name: str) -> bool:
    """Whether every folder on the way from ``folder`` to ``name`` is a real one (no link)."""
    for part in PurePosixPath(name).parts[:-1]:
        folder = folder / part
        if folder.is_symlink() or not folder.is_dir():
            return False
    return True


def inside(name: str) -> bool:
    """Whether a listed name is a plain relative path below the folder (no ``..``, no root)."""
    p = PurePosixPath(name)
    return bool(name) and not p.is_absolute() and ".." not in p.parts and "\\" not in name
