"""What a sweep writes besides its runs, and what it says when a write fails.

:func:`write_tables` writes ``sweep.csv`` and ``sweep.json`` (:mod:`.report`),
:func:`write_figure` ``sweep.png`` (:mod:`.plot`); an OS error there, or while a run's folder
is written, becomes :func:`unwritable`'s one-line :class:`~.spec.SweepError` (the sweep stops;
what was written stays, and a rerun resumes). :func:`missing_outputs` notes the runs done
before without the figures or replay asked for now.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any, TextIO

from vffnull.app.folders import reason
from vffnull.app.sweep.folder import SweepFolder
from vffnull.app.sweep.plot import sweep_figure
from vffnull.app.sweep.report import csv_text, json_text
from vffnull.app.sweep.spec import SweepError, SweepSpec
from vffnull.obstacles.names import printable
from vffnull.viz.files import write_atomic

__all__ = ["missing_outputs", "unwritable", "write_figure", "write_tables"]


def missing_outputs(
    folder: SweepFolder, done: Sequence[str], plots: bool, replay: bool
) -> str | None:
    """A note for runs done before without the figures or replay asked for now (they are
    kept as they are), or None."""
    lacking = [
        run
        for run in done
        if (plots and not (folder.runs / run / "figures").is_dir())
        or (replay and not (folder.runs / run / "replay.html").is_file())
    ]
    if not lacking:
        return None
    what = " and ".join(w for w, asked in (("figures", plots), ("replay.html", replay)) if asked)
    return (
        f"vffnull: note: {len(lacking)} run(s) done before have no {what} and are kept as "
        f"they are (--plots and --replay apply to the runs computed now; for every run's, "
        f"use another --out)"
    )


def write_tables(folder: SweepFolder, spec: SweepSpec, rows: list[dict[str, Any]]) -> None:
    """Write ``sweep.csv`` and ``sweep.json`` from the rows (atomically; OSError if not)."""
    write_atomic(folder.root / "sweep.csv", csv_text(spec.keys, rows))
    write_atomic(folder.root / "sweep.json", json_text(folder.record, spec.keys, rows))


def unwritable(folder: SweepFolder, what: str, exc: OSError) -> SweepError:
    """The error of an output the sweep could not write (it stops; what was written stays)."""
    where = f" ({exc.filename})" if exc.filename else ""
    return SweepError(
        f"--out {folder.root}: {what} could not be written{where}: {reason(exc)}; the runs "
        "written before are kept: run the same command again to resume once the folder takes "
        "files"
    )


def write_figure(
    folder: SweepFolder, spec: SweepSpec, rows: list[dict[str, Any]], stream: TextIO | None
) -> SweepError | None:
    """Draw and write sweep.png; a figure that cannot be drawn from the rows (values beyond
    what matplotlib can place) is a warning, a file that cannot be written an error."""
    centres = {k: d.centre for k, d in spec.random}
    title = f"sweep {Path(spec.source).stem}: {spec.scenario}"
    try:
        png = sweep_figure(spec.keys, centres, rows, title)
    except (ValueError, OverflowError, FloatingPointError) as exc:
        if stream is not None:
            print(
                f"vffnull: warning: sweep.png could not be drawn ({type(exc).__name__}: "
                f"{printable(str(exc))}); sweep.csv and sweep.json hold the rows",
                file=stream,
            )
        return None
    try:
        write_atomic(folder.root / "sweep.png", png)
    except OSError as exc:
        return unwritable(folder, "sweep.png", exc)
    return None
