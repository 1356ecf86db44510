"""The sweep's output folder: what is done, what is another sweep's, and atomic writes.

Layout: ``DIR/sweep.json`` (the spec, the runs and their rows), ``DIR/sweep.csv``,
``DIR/sweep.png`` and ``DIR/runs/<id>/`` (``summary.json``, ``timeseries.npz``, figures and
replay when asked, and ``run.json``: the run's overrides and the scenario's hash).

- A run folder appears whole or not at all: it is written as ``runs/.<id>.partial-<pid>/`` and
  renamed. A run is done when its ``run.json`` matches the run (same overrides, duration,
  scenario file and robot files: the URDF and its meshes,
  :func:`~vffnull.model.digest.compute_robot_digest`) and its ``summary.json`` reads, with a
  final status (any but ``"interrupted"``), the files it lists present and those of its
  manifest with their size and SHA-256 (:mod:`vffnull.app.outputs`); a rerun of the same
  sweep skips it.
- The tables and the figure are written atomically (:func:`vffnull.viz.files.write_atomic`).
- ``sweep.json`` is written before any run: a folder that holds another sweep (another spec,
  another scenario file, edited robot files) is refused unless ``force``, and so is a
  non-empty folder that holds no sweep. Nothing but the sweep's own files is ever removed
  (with ``force``: the run folders of the replaced sweep that the new one does not have,
  recognised by their ``run.json``).
- One sweep at a time writes into a folder (an exclusive lock on ``DIR/.sweep.lock``).
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import shutil
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from vffnull.app.folders import (
    OutputError,
    check_folder_path,
    create_folder,
    probe_folder,
    reason,
)
from vffnull.app.sweep.expand import SweepPoint
from vffnull.app.sweep.spec import SweepError, SweepSpec
from vffnull.app.sweep.task import RunResult
from vffnull.obstacles.names import printable
from vffnull.sim import STATUSES
from vffnull.viz.files import write_atomic

__all__ = ["RECORD", "SweepFolder"]

#: the sweep's record in its folder
RECORD = "sweep.json"
_OURS = ("sweep.json", "sweep.csv", "sweep.png", "runs", ".sweep.lock")


def _read_json(path: Path) -> Any:
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None


def _matches(folder: Path, name: str, entry: Any) -> bool:
    """Whether a run's file has the size and SHA-256 its summary's manifest gives."""
    rel = Path(name)
    if not isinstance(entry, dict) or rel.is_absolute() or ".." in rel.parts:
        return False
    path = folder / rel
    try:
        if path.stat().st_size != entry.get("bytes"):
            return False
        return hashlib.sha256(path.read_bytes()).hexdigest() == entry.get("sha256")
    except OSError:
        return False


def _differs(old: dict[str, Any], new: dict[str, Any]) -> str:
    """What differs between two sweep records, in words."""
    a, b = old.get("spec", {}), new["spec"]
    if a.get("scenario") != b["scenario"]:
        return f"scenario {a.get('scenario')!r} there, {b['scenario']!r} here"
    if a.get("scenario_sha256") != b["scenario_sha256"]:
        return "the scenario file has changed since"
    if a.get("robot_sha256") != b.get("robot_sha256"):
        return "the robot's files (its URDF or meshes) have changed since"
    for key in ("duration", "grid", "random"):
        if a.get(key) != b.get(key):
            return f"its {key} differs"
    return "its runs differ (another numpy draws other samples)"


class SweepFolder:
    """The output folder of one sweep (see the module docstring).

    Args:
        root: The folder (created when the sweep starts).
        spec: The sweep.
        points: Its runs.
    """

    def __init__(
        self,
        root: str | Path,
        spec: SweepSpec,
        points: tuple[SweepPoint, ...],
        robot_sha256: str = "",
    ) -> None:
        self._given = root  # (as given: Path("") would be the current folder)
        self.root = Path(root)
        self.runs = self.root / "runs"
        self.spec = spec
        self.points = points
        self.robot_sha256 = robot_sha256
        spec_record = spec.as_dict() | {"robot_sha256": robot_sha256}
        self.record = json.loads(
            json.dumps(
                {"spec": spec_record, "runs": [[p.run_id, list(p.overrides)] for p in points]}
            )
        )

    def _shown(self) -> str:
        return printable(str(self.root))

    def check(self, force: bool) -> None:
        """Refuse a folder that is not this sweep's (see the module docstring).

        Raises:
            SweepError: A file in the way, another sweep's folder, or a non-empty folder
                without a sweep, and ``force`` is False.
        """
        try:
            check_folder_path(self._given)
        except OutputError as exc:  # (a file, a path under one, a symlink to nothing, /proc)
            raise SweepError(str(exc)) from None
        if not self.root.is_dir() or force:
            return
        old = _read_json(self.root / RECORD)
        if isinstance(old, dict) and "spec" in old:
            if old.get("spec") != self.record["spec"] or old.get("runs") != self.record["runs"]:
                raise SweepError(
                    f"--out {self._shown()} holds another sweep ({_differs(old, self.record)}); "
                    "use another --out, or --force to replace it"
                )
        elif any(p.name not in _OURS for p in self.root.iterdir()) or old is not None:
            raise SweepError(
                f"--out {self._shown()} is not empty and holds no sweep ({RECORD}); use another "
                "--out, or --force to write the sweep into it"
            )

    @contextlib.contextmanager
    def locked(self) -> Iterator[None]:
        """Hold the folder's lock (created with the folder) while the sweep writes.

        Raises:
            SweepError: The folder cannot be created or takes no files (say, immutable).
        """
        try:
            create_folder(self.root)
            probe_folder(self.root)
        except OutputError as exc:
            raise SweepError(str(exc)) from None
        try:
            import fcntl
        except ImportError:  # pragma: no cover  (not POSIX: no lock)
            yield
            return
        with (self.root / ".sweep.lock").open("a") as fh:
            try:
                fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                raise SweepError(
                    f"--out {self._shown()}: another vffnull sweep is writing into this folder"
                ) from None
            try:
                yield
            finally:
                fcntl.flock(fh, fcntl.LOCK_UN)

    def prepare(self, force: bool) -> None:
        """Clear what an interrupted writer left, and (``force``) the replaced sweep's extra
        runs; write the record.

        Raises:
            SweepError: ``runs/`` or the record cannot be written (``runs`` a file, say).
        """
        try:
            self._prepare(force)
        except OSError as exc:
            where = f" ({exc.filename})" if exc.filename else ""
            raise SweepError(
                f"--out {self._shown()}: the sweep's files cannot be written there{where}: "
                f"{reason(exc)}"
            ) from None

    def _prepare(self, force: bool) -> None:
        if self.runs.exists() and not self.runs.is_dir():
            raise NotADirectoryError(20, "runs is not a folder", str(self.runs))
        self.runs.mkdir(parents=True, exist_ok=True)
        ids = {p.run_id for p in self.points}
        for entry in self.runs.iterdir():
            leftover = entry.name.startswith(".") and (
                ".partial-" in entry.name or ".old-" in entry.name
            )
            stale = force and entry.name not in ids and (entry / "run.json").is_file()
            if entry.is_dir() and (leftover or stale):
                shutil.rmtree(entry, ignore_errors=True)
        write_atomic(self.root / RECORD, json.dumps(self.record | {"rows": []}, indent=1) + "\n")

    def _run_record(self, point: SweepPoint) -> dict[str, Any]:
        return {
            "run": point.run_id,
            "set": list(point.overrides),
            "duration": self.spec.duration,
            "scenario": self.spec.scenario,
            "scenario_sha256": self.spec.scenario_sha256,
            "robot_sha256": self.robot_sha256,
        }

    def completed(self, point: SweepPoint) -> dict[str, Any] | None:
        """The summary of a run done earlier, or None (not done, or not done whole)."""
        folder = self.runs / point.run_id
        if _read_json(folder / "run.json") != self._run_record(point):
            return None
        summary = _read_json(folder / "summary.json")
        if not isinstance(summary, dict):
            return None
        if summary.get("status") not in STATUSES or summary.get("status") == "interrupted":
            return None
        files = summary.get("files", [])
        if not isinstance(files, list) or not all((folder / str(f)).is_file() for f in files):
            return None
        manifest = summary.get("manifest", {})
        if not isinstance(manifest, dict) or not all(
            _matches(folder, str(name), entry) for name, entry in manifest.items()
        ):
            return None
        return summary

    def store(self, point: SweepPoint, result: RunResult) -> None:
        """Write a finished run's files into ``runs/<id>/`` (whole or not at all: interrupted
        half-way, by Ctrl-C say, it leaves the folder as it was)."""
        final = self.runs / point.run_id
        tmp = self.runs / f".{point.run_id}.partial-{os.getpid()}"
        old = self.runs / f".{point.run_id}.old-{os.getpid()}"
        try:
            self._store(point, result, final, tmp, old)
        except BaseException:
            shutil.rmtree(tmp, ignore_errors=True)
            if old.exists() and not final.exists():
                os.replace(old, final)
            shutil.rmtree(old, ignore_errors=True)
            raise

    def _store(
        self, point: SweepPoint, result: RunResult, final: Path, tmp: Path, old: Path
    ) -> None:
        shutil.rmtree(tmp, ignore_errors=True)
        tmp.mkdir(parents=True)
        for rel, data in result.files:
            target = tmp / rel
            if Path(rel).is_absolute() or ".." in Path(rel).parts:
                raise SweepError(f"run {point.run_id}: a worker returned the path {rel!r}")
            target.parent.mkdir(parents=True, exist_ok=True)
            target.write_bytes(data)
        (tmp / "run.json").write_text(json.dumps(self._run_record(point), indent=1) + "\n")
        if final.exists():
            shutil.rmtree(old, ignore_errors=True)
            os.replace(final, old)
            os.replace(tmp, final)
            shutil.rmtree(old, ignore_errors=True)
        else:
            os.replace(tmp, final)
