"""``vffnull survey``: every arm chain's scenario run with the field on and off, as a table.

The chains are those of :func:`~vffnull.app.survey.chains.compute_arm_chains` for each robot
(every robot of example-robot-data by default); each chain's row comes from
:func:`~vffnull.app.survey.row.survey_chain`, one chain after the other or on ``jobs`` local
processes. A chain that fails gives a row with its status and reason; Ctrl-C stops the survey
and keeps the rows done (``--out`` gets them, marked as an interrupted survey).
"""

from __future__ import annotations

import argparse
import json
import math
import multiprocessing
import os
import sys
import time
from collections.abc import Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from pathlib import Path

from vffnull.app.folders import (
    OutputError,
    create_folder,
    prepare_folder,
    reason,
)
from vffnull.app.interrupts import Interrupts
from vffnull.app.survey.case import SURVEY_RATE_HZ
from vffnull.app.survey.chains import MIN_JOINTS, ArmChain, compute_arm_chains
from vffnull.app.survey.row import SurveyOptions, SurveyRow, survey_chain
from vffnull.app.survey.table import format_table
from vffnull.app.sweep.task import ignore_sigint
from vffnull.app.terminal import printable
from vffnull.errors import ModelError, VffnullError
from vffnull.scenario.checks import package_folders
from vffnull.sim.arguments import MAX_TICKS
from vffnull.viz.files import write_atomic

__all__ = ["EXIT_INTERRUPTED", "EXIT_NOT_OK", "compute_chains", "run_survey", "survey_command"]

#: exit code of a survey in which some chain did not end ok
EXIT_NOT_OK = 4
#: exit code of a survey stopped by Ctrl-C (or SIGTERM)
EXIT_INTERRUPTED = 130


def compute_chains(
    robots: Sequence[str],
    arms: str = "all",
    package_dirs: Sequence[str] = (),
    *,
    named: bool = True,
) -> tuple[list[ArmChain], list[SurveyRow]]:
    """The chains to survey, and a row for each robot whose URDF is refused or has none.

    Args:
        robots: Robot names or URDF paths; ``ROBOT:TIP`` names the chain's tip.
        arms: ``"all"`` chains of each robot, or its ``"first"``.
        package_dirs: Extra folders for mesh paths.
        named: The user named these robots: one without an arm chain gets a row saying so
            (False, for every robot of example-robot-data: legged robots are left out).
    """
    chains: list[ArmChain] = []
    rows: list[SurveyRow] = []
    for item in robots:
        robot, sep, tip = item.rpartition(":")
        if sep and robot and tip:
            chains.append(ArmChain(robot, tip, (), item))
            continue
        try:
            found = compute_arm_chains(item, package_dirs)
        except ModelError as exc:
            rows.append(
                SurveyRow(item, None, None, "error", reason=printable(" ".join(str(exc).split())))
            )
            continue
        if not found and (named or len(robots) == 1):
            rows.append(
                SurveyRow(
                    item, None, None, "error",
                    reason=f"no arm chain (a path of at least {MIN_JOINTS} moving joints from "
                    "the root that is not a leg, a finger or a head); give ROBOT:TIP",
                )
            )  # fmt: skip
        chains += found if arms == "all" else found[:1]
    return chains, rows


def _pool_rows(
    chains: Sequence[ArmChain], options: SurveyOptions, jobs: int
) -> Iterator[SurveyRow]:
    context = multiprocessing.get_context("spawn")
    pool = ProcessPoolExecutor(
        jobs, mp_context=context, initializer=ignore_sigint, initargs=(os.getpid(),)
    )
    before = {p.pid for p in multiprocessing.active_children()}
    done_all = False
    try:
        futures: dict[Future[SurveyRow], ArmChain] = {
            pool.submit(survey_chain, c, options): c for c in chains
        }
        while futures:
            done, _ = wait(futures, return_when=FIRST_COMPLETED)
            for future in done:
                chain = futures.pop(future)
                try:
                    yield future.result()
                except Exception as exc:  # the worker died
                    yield SurveyRow(chain.label, None, None, "error", reason=f"worker: {exc!r}")
        done_all = True
    finally:
        pool.shutdown(wait=done_all, cancel_futures=True)
        if not done_all:
            for process in multiprocessing.active_children():
                if process.pid not in before:
                    process.terminate()


def run_survey(
    chains: Sequence[ArmChain],
    options: SurveyOptions,
    interrupts: Interrupts,
    jobs: int = 1,
    quiet: bool = False,
) -> tuple[list[SurveyRow], bool]:
    """Survey the chains; returns the rows done (in the chains' order) and whether it was
    interrupted."""
    rows: dict[str, SurveyRow] = {}
    start = time.perf_counter()

    def note(row: SurveyRow) -> None:
        rows[row.robot] = row
        if not quiet:
            print(
                f"vffnull survey: [{len(rows)}/{len(chains)}] {printable(row.robot)}: "
                f"{row.status} ({row.wall_s:.1f} s, {time.perf_counter() - start:.0f} s in all)",
                file=sys.stderr,
            )

    interrupted = False
    try:
        if jobs > 1 and len(chains) > 1:
            for row in _pool_rows(chains, options, jobs):
                note(row)
        else:
            for chain in chains:
                with interrupts.at_ticks():
                    row = survey_chain(chain, options, on_tick=interrupts.check)
                if row.status == "interrupted" or interrupts.received:
                    interrupted = True
                    break
                note(row)
    except KeyboardInterrupt:
        interrupted = True
    order = [c.label for c in chains]
    return [rows[k] for k in order if k in rows], interrupted


def _write(out: Path, text: str, rows: Sequence[SurveyRow], meta: dict) -> None:
    """Write the table and the rows into ``out`` (checked before the runs; the table is on
    stdout already, whatever happens here).

    Raises:
        OutputError: A file could not be written (the message names it and says why).
    """
    body = {**meta, "rows": [r.as_dict() for r in rows]}
    files = {
        "survey.md": text.encode(),
        "survey.json": (json.dumps(body, indent=1, allow_nan=False) + "\n").encode(),
    }
    create_folder(out)
    for name, data in files.items():
        try:
            write_atomic(out / name, data)
        except OSError as exc:
            raise OutputError(f"{out / name}: cannot write it: {reason(exc)}", path=out) from None


def survey_command(args: argparse.Namespace, interrupts: Interrupts) -> int:
    """The ``vffnull survey`` command (arguments as :mod:`vffnull.app.cli` parses them)."""
    from vffnull.model.example_robots import example_robot_names

    if args.duration is not None and not (math.isfinite(args.duration) and args.duration > 0):
        raise VffnullError(f"--duration must be a finite number > 0 [s], got {args.duration}")
    if args.duration is not None and args.duration * SURVEY_RATE_HZ > MAX_TICKS:
        raise VffnullError(
            f"--duration {args.duration:g} s is {args.duration * SURVEY_RATE_HZ:.3g} control "
            f"ticks at {SURVEY_RATE_HZ:g} Hz, more than the limit of {MAX_TICKS:,}"
        )
    if args.jobs < 1:
        raise VffnullError(f"--jobs must be at least 1, got {args.jobs}")
    if args.out is not None:
        prepare_folder(args.out)  # (before the runs: a bad --out loses no row)
    if args.robots is None:
        robots = example_robot_names()
    else:
        robots = [r.strip() for r in args.robots.split(",") if r.strip()]
        if not robots:
            raise VffnullError(
                f"--robots {args.robots!r}: no robot given; give names or URDF paths separated "
                "by commas, or leave --robots out for every robot of example-robot-data"
            )
    dirs = tuple(str(d) for d in package_folders(args.package_dir))
    options = SurveyOptions(args.duration or 6.0, args.meshes, dirs)
    chains, refused = compute_chains(
        robots, args.arms, options.package_dirs, named=args.robots is not None
    )
    start = time.perf_counter()
    rows, interrupted = run_survey(chains, options, interrupts, args.jobs, args.quiet)
    rows = refused + rows
    wall = time.perf_counter() - start
    text = format_table(rows, options, wall, interrupted=interrupted, planned=len(chains))
    print(text)
    if args.out is not None:
        meta = {
            "duration_s": options.duration,
            "meshes": options.meshes,
            "wall_time_s": wall,
            "interrupted": interrupted,
            "chains": len(chains),
        }
        _write(Path(args.out), text, rows, meta)
    if interrupted:
        print(f"vffnull: survey interrupted; {len(rows)} rows kept", file=sys.stderr)
        return EXIT_INTERRUPTED
    return EXIT_NOT_OK if any(r.status != "ok" for r in rows) else 0
