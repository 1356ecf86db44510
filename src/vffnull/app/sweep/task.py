"""One run of a sweep, as a worker process executes it (a local pool's or a Ray worker's).

A run is a normal run: :func:`execute` loads the scenario with the run's overrides and the
sweep's duration exactly as ``vffnull run SCENARIO --set ... --duration ...`` does, assembles
it with :func:`~vffnull.app.runner.build_run` and runs it with
:func:`~vffnull.app.runner.run_scenario`, so its numbers are that command's to the last bit.
The outputs are written in a temporary folder of the worker and returned as bytes: the parent
writes them into the sweep's folder (atomically, run by run), so that the nodes of a cluster
need no shared output folder.

Each worker process keeps the robots it has loaded (:data:`_ROBOTS`, keyed by the robot's
source, tip, task and locked joints) and reuses them across its runs; the numba kernels come
from numba's on-disk cache.
"""

from __future__ import annotations

import os
import signal
import tempfile
import threading
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from vffnull.app.run import Run
from vffnull.app.runner import build_run, run_scenario
from vffnull.errors import VffnullError
from vffnull.model.robot import Robot
from vffnull.scenario import Scenario, load_scenario

__all__ = ["RunResult", "RunTask", "execute", "ignore_sigint", "load_run"]

#: robots loaded by this process, by (source, tip, task, locked joints)
_ROBOTS: dict[tuple[object, ...], Robot] = {}
_MAX_ROBOTS = 8


@dataclass(frozen=True)
class RunTask:
    """What a worker needs for one run (plain data: it is pickled to the worker).

    Attributes:
        run_id: The run's folder name.
        scenario: The scenario file (absolute path; on a cluster, the same path on every node).
        overrides: Its ``KEY=VALUE`` overrides.
        duration: The sweep's duration [s], or None for the scenario's.
        plots: Write the figures.
        replay: Write replay.html.
        package_dirs: Folders for the URDF's mesh paths, first (``--package-dir``; absolute).
    """

    run_id: str
    scenario: str
    overrides: tuple[str, ...]
    duration: float | None
    plots: bool = False
    replay: bool = False
    package_dirs: tuple[str, ...] = ()


@dataclass(frozen=True)
class RunResult:
    """What a worker sends back.

    Attributes:
        run_id: The run's folder name.
        status: One of :data:`vffnull.sim.STATUSES`.
        message: What stopped a run that is not ``"ok"``, else None.
        summary_json: The text of its summary.json, or None when the run failed before it
            had one (an error while loading or assembling it).
        files: ``(relative path, content)`` of every file the run wrote, summary.json included.
        wall_time: Wall-clock time of the whole task in the worker [s].
    """

    run_id: str
    status: str
    message: str | None
    summary_json: str | None
    files: tuple[tuple[str, bytes], ...]
    wall_time: float


#: how often [s] a worker checks that its parent is alive
PARENT_CHECK = 1.0


def ignore_sigint(parent: int | None = None) -> None:
    """Worker initializer: Ctrl-C is the parent's to handle (it stops the workers itself);
    and a worker whose parent is gone (killed with SIGKILL, which it cannot clean up after)
    exits within :data:`PARENT_CHECK`, instead of idling on as an orphan.

    Args:
        parent: The parent's process id, passed by the parent (``initargs=(os.getpid(),)``):
            a parent killed while the worker was still starting is noticed too. None: the
            worker's parent now.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    expected = os.getppid() if parent is None else parent

    def watch() -> None:
        while True:
            if os.getppid() != expected:
                os._exit(1)
            time.sleep(PARENT_CHECK)

    threading.Thread(target=watch, name="vffnull-parent-watch", daemon=True).start()


def _robot_key(scenario: Scenario) -> tuple[object, ...]:
    spec = scenario.robot
    source = str(spec.urdf) if spec.urdf is not None else str(spec.example_robot)
    return (source, spec.tip, spec.task, tuple(sorted(spec.locked.items())), spec.package_dirs)


def load_run(
    scenario_file: str | Path,
    overrides: tuple[str, ...],
    duration: float | None,
    package_dirs: Sequence[str] = (),
) -> Run:
    """The assembled run of a scenario with overrides (and ``--package-dir`` folders), as
    ``vffnull run`` makes it, with the robot loaded at most once per process.

    Raises:
        VffnullError: The scenario, its overrides or its robot are refused.
    """
    extra = (f"duration={duration!r}",) if duration is not None else ()  # (as vffnull run)
    scenario = load_scenario(scenario_file, (*overrides, *extra)).with_package_dirs(package_dirs)
    key = _robot_key(scenario)
    robot = _ROBOTS.get(key)
    run = build_run(scenario, robot=robot)
    if robot is None:
        if len(_ROBOTS) >= _MAX_ROBOTS:
            _ROBOTS.pop(next(iter(_ROBOTS)))
        _ROBOTS[key] = run.robot
    return run


def _read_tree(folder: Path) -> tuple[tuple[str, bytes], ...]:
    return tuple(
        (p.relative_to(folder).as_posix(), p.read_bytes())
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    )


def execute(task: RunTask) -> RunResult:
    """Run one sweep run; any error becomes a ``"failed"`` result (a failing run does not stop
    the sweep)."""
    start = time.perf_counter()
    try:
        run = load_run(task.scenario, task.overrides, task.duration, task.package_dirs)
        with tempfile.TemporaryDirectory(prefix="vffnull-run-") as tmp:
            out = run_scenario(run, tmp, plots=task.plots, replay=task.replay)
            files = _read_tree(Path(tmp))
    except Exception as exc:
        own = isinstance(exc, VffnullError) and str(exc)
        message = str(exc) if own else f"{type(exc).__name__}: {exc}"
        return RunResult(task.run_id, "failed", message, None, (), time.perf_counter() - start)
    summary = dict(files)["summary.json"].decode("utf-8")
    return RunResult(
        task.run_id,
        str(out.summary["status"]),
        out.summary["error"],
        summary,
        files,
        time.perf_counter() - start,
    )
