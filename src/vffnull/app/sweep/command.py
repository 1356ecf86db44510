"""``vffnull sweep SWEEP.toml``: every run of a sweep, on local processes or on Ray.

The order of things: the sweep file is read and expanded (:mod:`.spec`, :mod:`.expand`); the
output folder is checked (:mod:`.folder`: another sweep's folder is refused unless ``force``);
every run is checked (:mod:`.checks`), all before any run starts; then the runs not done yet
go to the executor (:mod:`.pool`, or :mod:`.ray_pool` with ``ray``), each result is written as
it comes, with a progress bar (:mod:`.progress`), and at the end (or on Ctrl-C) ``sweep.csv``,
``sweep.json`` (:mod:`.report`) and ``sweep.png`` (:mod:`.plot`) are written from all the rows.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import signal
import sys
import time
from collections.abc import Generator, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TextIO

from vffnull.app.interrupts import Interrupted, Interrupts
from vffnull.app.runner import simulate_run
from vffnull.app.sweep.checks import check_points
from vffnull.app.sweep.expand import SweepPoint, expand
from vffnull.app.sweep.folder import SweepFolder
from vffnull.app.sweep.pool import pool_results
from vffnull.app.sweep.progress import SweepProgress
from vffnull.app.sweep.ray_pool import connect_ray, import_ray, ray_results
from vffnull.app.sweep.report import PENDING, make_row
from vffnull.app.sweep.spec import SweepError, SweepSpec, canonical_key, load_sweep
from vffnull.app.sweep.task import RunResult, RunTask, load_run
from vffnull.app.sweep.writing import missing_outputs, unwritable, write_figure, write_tables
from vffnull.errors import VffnullError
from vffnull.kernel.cache import cache_present
from vffnull.model.digest import compute_robot_digest
from vffnull.scenario import load_scenario

__all__ = [
    "EXIT_INTERRUPTED",
    "EXIT_NOT_OK",
    "SweepOutcome",
    "default_workers",
    "format_outcome",
    "run_sweep",
    "sweep_command",
]

#: exit code of a sweep in which some run did not end ok
EXIT_NOT_OK = 4
#: exit code of a sweep stopped by Ctrl-C (or SIGTERM)
EXIT_INTERRUPTED = 130
_WRITE_EVERY = 10.0  # [s] between rewrites of sweep.csv / sweep.json while the sweep runs


@dataclass(frozen=True)
class SweepOutcome:
    """What a sweep did.

    Attributes:
        out_dir: Its folder.
        rows: One row per run, in run order (see :func:`~.report.make_row`).
        skipped: Runs found done in the folder and not run again.
        interrupted: Stopped by Ctrl-C or SIGTERM.
        code: The exit code: 0 all ok, :data:`EXIT_NOT_OK`, or :data:`EXIT_INTERRUPTED`.
    """

    out_dir: Path
    rows: tuple[dict[str, Any], ...]
    skipped: int
    interrupted: bool
    code: int


def default_workers() -> int:
    """The cores this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover  (not Linux)
        return os.cpu_count() or 1


def _compile_notice(stream: TextIO | None) -> None:
    """Say so on a cold numba cache, before the checks (whose first run compiles them)."""
    if stream is not None and not cache_present():
        print(
            "vffnull: compiling the controller's numba kernels first (once; about 20-30 s, "
            "cached afterwards)",
            file=stream,
            flush=True,
        )


def _warm_kernels(spec: SweepSpec, stream: TextIO | None, package_dirs: Sequence[str]) -> None:
    """Load the numba kernels here, compiling them once if numba's cache lacks them or holds
    them for an older source (two ticks of the scenario), so that the workers load them
    instead of each compiling them (the checks before, which assemble every run, have
    usually compiled them already: see :func:`_compile_notice`)."""
    run = load_run(spec.scenario_path, (), spec.duration, package_dirs)
    if simulate_run(run, duration=2 * run.scenario.controller.period).status == "interrupted":
        raise KeyboardInterrupt  # simulate turns Ctrl-C into a status: here it stops the sweep


class _Terminate:
    """While active, SIGTERM raises KeyboardInterrupt (so it stops a sweep as Ctrl-C does),
    unless the program already handles SIGTERM (the command line does: its handler raises it)."""

    def __enter__(self) -> None:
        self.previous: Any = None
        try:
            if signal.getsignal(signal.SIGTERM) == signal.SIG_DFL:
                self.previous = signal.signal(signal.SIGTERM, self._raise)
        except ValueError:  # not the main thread
            self.previous = None

    @staticmethod
    def _raise(signum: int, frame: object) -> None:
        raise Interrupted  # (a KeyboardInterrupt: see vffnull.app.interrupts for why a subclass)

    def __exit__(self, *exc: object) -> None:
        if self.previous is not None:
            signal.signal(signal.SIGTERM, self.previous)


def _robot_digest(spec: SweepSpec, points: tuple[SweepPoint, ...], dirs: Sequence[str]) -> str:
    """One digest of the robot files of every run (:func:`compute_robot_digest` of each
    robot the runs use: the scenario's, and those of runs that set the keys naming the robot's
    files, :data:`_ROBOT_FILE_KEYS`); "" when a scenario or robot is refused (the checks
    before the runs then say why)."""
    variants = {(), *(tuple(o for o in p.overrides if _names_files(o)) for p in points)}
    digests = set()
    try:
        for overrides in sorted(variants):
            robot = load_scenario(spec.scenario_path, overrides).with_package_dirs(dirs).robot
            source = robot.urdf if robot.urdf is not None else str(robot.example_robot)
            digests.add(compute_robot_digest(source, robot.package_dirs))
    except VffnullError:
        return ""
    return hashlib.sha256("\n".join(sorted(digests)).encode()).hexdigest()


#: the scenario keys that name the robot's files (a sweep of robot.q0 keeps one robot)
_ROBOT_FILE_KEYS = ("robot.urdf", "robot.example_robot", "robot.package_dirs")


def _names_files(override: str) -> bool:
    key = canonical_key(override.partition("=")[0])
    return key in _ROBOT_FILE_KEYS or key.startswith("robot.package_dirs.")


@contextlib.contextmanager
def _ray_session(ray: bool, workers: int, address: str | None) -> Iterator[None]:
    """With ``ray``: connected to Ray (:func:`connect_ray`) until the block ends."""
    if not ray:
        yield
        return
    module = connect_ray(workers, address)
    try:
        yield
    finally:
        module.shutdown()


def _results(tasks: list[RunTask], workers: int, ray: bool) -> Generator[RunResult, None, None]:
    return ray_results(tasks, workers) if ray else pool_results(tasks, workers)


def run_sweep(
    path: str | Path,
    out: str | Path | None = None,
    *,
    workers: int | None = None,
    ray: bool = False,
    address: str | None = None,
    force: bool = False,
    plots: bool = False,
    replay: bool = False,
    stream: TextIO | None = sys.stderr,
    package_dirs: Sequence[str | os.PathLike[str]] = (),
    interrupts: Interrupts | None = None,
) -> SweepOutcome:
    """Run a sweep (see the module docstring).

    Args:
        path: The sweep file.
        out: Its output folder (default: ``out/<sweep file name>/``).
        workers: Processes (local pool) or CPUs (local Ray instance); default: this
            machine's cores.
        ray: Run on Ray: a local instance, or the cluster at ``address``.
        address: A Ray cluster's address (with ``ray``).
        force: Replace another sweep in ``out``, or write into a non-empty folder.
        plots: Write each run's figures.
        replay: Write each run's replay.html.
        stream: Where progress and notices go (None: nowhere).
        package_dirs: Folders where the URDF's mesh paths are looked up first (the
            ``--package-dir`` option; relative to the current folder).
        interrupts: The command line's signal handlers: a signal they received while the
            sweep was set up, whose exception a library's import swallowed, stops it before
            anything is written.

    Raises:
        SweepError: A bad sweep file, key or value, folder, worker count, or no Ray with
            ``ray``; raised before any run starts.
    """
    spec = load_sweep(path)
    points = expand(spec)
    dirs = tuple(str(Path(d).expanduser().resolve()) for d in package_dirs)
    n_workers = default_workers() if workers is None else workers
    if n_workers < 1:
        raise SweepError(f"--workers must be >= 1, got {n_workers}")
    if ray:
        import_ray()
    folder = SweepFolder(
        out if out is not None else Path("out") / Path(spec.source).stem,
        spec,
        points,
        _robot_digest(spec, points, dirs),
    )
    folder.check(force)
    if stream is not None and len(points) >= 200:
        print(f"vffnull: checking the {len(points)} runs", file=stream, flush=True)
    _compile_notice(stream)
    check_points(spec, points, package_dirs=dirs)
    by_id = {p.run_id: p for p in points}
    rows: dict[str, dict[str, Any]] = {}
    interrupted = False
    failure: SweepError | None = None  # an output that could not be written (the sweep stops)
    if interrupts is not None and interrupts.received:
        raise Interrupted  # (received while loading, and swallowed there)
    # (Ray first: a connection that fails leaves the output folder as it was)
    with _ray_session(ray, n_workers, address), folder.locked(), _Terminate():
        folder.check(force)
        folder.prepare(force)
        for p in points:
            summary = folder.completed(p)
            if summary is not None:
                rows[p.run_id] = make_row(p, str(summary["status"]), summary)
        skipped = len(rows)
        todo = [p for p in points if p.run_id not in rows]
        note = missing_outputs(folder, list(rows), plots, replay) if stream is not None else None
        if note is not None:
            print(note, file=stream, flush=True)
        old_ok = sum(r["status"] == "ok" for r in rows.values())
        progress = SweepProgress(len(points), old_ok, skipped - old_ok, stream is not None, stream)
        try:
            if todo:
                _warm_kernels(spec, stream, dirs)
                tasks = [
                    RunTask(
                        p.run_id,
                        str(spec.scenario_path),
                        p.overrides,
                        spec.duration,
                        plots,
                        replay,
                        dirs,
                    )
                    for p in todo
                ]
                results = _results(tasks, min(n_workers, len(tasks)), ray)
                last = time.perf_counter()
                try:
                    for result in results:
                        point = by_id[result.run_id]
                        try:
                            rows[point.run_id] = _finish(folder, point, result)
                            if time.perf_counter() - last > _WRITE_EVERY:
                                write_tables(folder, spec, _ordered(points, rows))
                                last = time.perf_counter()
                        except OSError as exc:
                            failure = unwritable(folder, f"run {point.run_id}", exc)
                            break
                        progress.update(rows[point.run_id], result.wall_time)
                finally:
                    results.close()
        except KeyboardInterrupt:
            interrupted = True
        finally:
            progress.close()
        ordered = _ordered(points, rows)
        try:
            write_tables(folder, spec, ordered)
        except OSError as exc:
            failure = failure or unwritable(folder, "sweep.csv and sweep.json", exc)
        if any(r["summary"] for r in ordered) and failure is None:
            failure = write_figure(folder, spec, ordered, stream)
    if failure is not None:
        raise failure
    bad = any(r["status"] != "ok" for r in ordered)
    code = EXIT_INTERRUPTED if interrupted else EXIT_NOT_OK if bad else 0
    return SweepOutcome(folder.root, tuple(ordered), skipped, interrupted, code)


def _finish(folder: SweepFolder, point: SweepPoint, result: RunResult) -> dict[str, Any]:
    """Write a result and make its row (an interrupted run is not written: a rerun does it)."""
    summary = None
    if result.summary_json is not None and result.status != "interrupted":
        folder.store(point, result)
        summary = json.loads(result.summary_json)
    return make_row(point, result.status, summary, result.message)


def _ordered(
    points: tuple[SweepPoint, ...], rows: dict[str, dict[str, Any]]
) -> list[dict[str, Any]]:
    return [rows.get(p.run_id) or make_row(p, PENDING) for p in points]


def format_outcome(outcome: SweepOutcome, limit: int = 10) -> str:
    """The lines ``vffnull sweep`` prints at the end."""
    counts: dict[str, int] = {}
    for row in outcome.rows:
        counts[row["status"]] = counts.get(row["status"], 0) + 1
    parts = ", ".join(f"{n} {status}" for status, n in counts.items())
    done = f" ({outcome.skipped} done before)" if outcome.skipped else ""
    n = len(outcome.rows)
    lines = [f"sweep: {n} run{'s' if n != 1 else ''}{done}: {parts}"]
    bad = [r for r in outcome.rows if r["status"] not in ("ok", PENDING)]
    for row in bad[:limit]:
        lines.append(f"  run {row['run']} {row['status']}: {row['summary'].get('error')}")
    if len(bad) > limit:
        lines.append(f"  ... and {len(bad) - limit} more (see sweep.csv)")
    files = (
        "sweep.csv, sweep.json, sweep.png, runs/<id>/"
        if any(r["summary"] for r in outcome.rows)  # sweep.png is drawn then
        else "sweep.csv, sweep.json"
    )
    lines.append(f"outputs in {outcome.out_dir}/ ({files})")
    return "\n".join(lines)


def sweep_command(args: Any, interrupts: Interrupts | None = None) -> int:
    """``vffnull sweep``: the parsed command line to an exit code (after Ctrl-C or SIGTERM,
    128 + the signal's number when ``interrupts``, the command's
    :class:`~vffnull.app.interrupts.Interrupts`, recorded it).

    ``--ray`` takes an optional address, so ``vffnull sweep --ray SWEEP.toml`` reads the file
    as the address; a ``.toml`` address with no sweep file is taken as the file.
    """
    sweep, ray = args.sweep, args.ray
    if sweep is None and ray and ray.endswith(".toml"):
        sweep, ray = ray, ""
    if sweep is None:
        raise SweepError("sweep: give a sweep file (vffnull sweep SWEEP.toml [--ray [ADDRESS]])")
    outcome = run_sweep(
        sweep,
        args.out,
        workers=args.workers,
        ray=ray is not None,
        address=ray or None,
        force=args.force,
        plots=args.plots,
        replay=args.replay,
        stream=None if args.quiet else sys.stderr,
        package_dirs=getattr(args, "package_dir", ()),
        interrupts=interrupts,
    )
    print(format_outcome(outcome))
    if outcome.interrupted:
        done = sum(r["status"] != PENDING for r in outcome.rows)
        print(
            f"vffnull: sweep interrupted: {done} of {len(outcome.rows)} runs done; run the same "
            "command again to resume",
            file=sys.stderr,
        )
        signalled = interrupts.exit_code() if interrupts is not None else None
        return signalled or outcome.code
    return outcome.code
