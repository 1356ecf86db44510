"""The ``vffnull`` command line: inspect, run, demo, bench, sweep, survey, scenarios.

User mistakes (a bad file, field, frame or joint, an output folder that cannot be written)
print one line ``vffnull: error: ...`` on stderr and exit with code 2, with no traceback.
Exit codes of ``run``: 0 ok, 2 user mistake or output failure, 3 diverged or failed run,
130 / 143 interrupted by SIGINT / SIGTERM (see :mod:`vffnull.app.interrupts`). Text from the
user's files is printed through :func:`vffnull.app.terminal.printable`.
"""

from __future__ import annotations

import argparse
import logging
import sys
import warnings
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from vffnull.app.folders import check_folder_path
from vffnull.app.interrupts import Interrupted, Interrupts, caused_by_interrupt, line_break
from vffnull.app.parser import build_parser
from vffnull.app.report import (
    EXIT_USER_ERROR,
    exit_code,
    fmt,
    format_summary,
    report_status,
    show_warning,
)
from vffnull.app.terminal import OneLineFormatter, printable
from vffnull.errors import VffnullError

__all__ = ["main"]


def _cmd_inspect(args: argparse.Namespace, interrupts: Interrupts) -> int:
    from vffnull.app.inspect_command import inspect_command

    return inspect_command(args)


def _default_out(name: str) -> str:
    """``out/<name>``, if the scenario's name is a plain folder name."""
    if not name or name in (".", "..") or "/" in name or "\0" in name:
        raise VffnullError(
            f"the scenario name {printable(repr(name))} is not a folder name; give --out"
        )
    return str(Path("out") / name)


def _run_one(
    path: str,
    out: str | None,
    overrides: Sequence[str],
    duration: float | None,
    plots: bool,
    replay: bool,
    live: bool,
    quiet: bool,
    interrupts: Interrupts,
    package_dirs: Sequence[str] = (),
) -> tuple[int, dict]:
    from vffnull.app.outputs import OutputFolder
    from vffnull.app.progress import RunProgress
    from vffnull.app.runner import build_run, simulate_run, write_outputs
    from vffnull.app.summary import compute_summary
    from vffnull.scenario import load_scenario

    # (--duration as the key it overrides: the load's checks of the expressions then cover
    # the shortened run only)
    extra = [f"duration={duration!r}"] if duration is not None else []
    scenario = load_scenario(path, [*overrides, *extra]).with_package_dirs(package_dirs)
    out_dir = out if out is not None else _default_out(scenario.name)
    with OutputFolder(out_dir) as folder:  # checked before anything is simulated
        try:
            _compile_notice()
            run = build_run(scenario)
            progress = RunProgress(scenario.name, not quiet)
            callbacks: list[Callable[[Any], None]] = [interrupts.check]
            if not quiet:
                callbacks.append(progress)
            viewer = None
            try:
                if live:
                    from vffnull.app.live_bridge import LiveBridge

                    viewer = LiveBridge(run)
                    callbacks.append(viewer.on_tick)

                def on_tick(info: Any) -> None:
                    for cb in callbacks:
                        cb(info)

                with interrupts.at_ticks():
                    result = simulate_run(run, on_tick=on_tick)
            finally:
                progress.close()
                if viewer is not None:
                    viewer.close()
            with interrupts.deferred():
                s = compute_summary(run, result)
                write_outputs(run, result, s, folder, plots=plots, replay=replay)
        finally:
            folder.remove_if_unused()
    return exit_code(s, interrupts), s | {"out_dir": str(out_dir)}


def _compile_notice() -> None:
    """Say so on stderr when this run must first compile the step's numba kernels."""
    from vffnull.kernel.cache import cache_present

    if not cache_present():
        print(
            "vffnull: compiling the controller's numba kernels first (once; about 20-30 s, "
            "cached afterwards)",
            file=sys.stderr,
        )


def _cmd_run(args: argparse.Namespace, interrupts: Interrupts) -> int:
    code, s = _run_one(
        args.scenario,
        args.out,
        args.overrides,
        args.duration,
        not args.no_plots,
        not args.no_replay,
        args.live,
        args.quiet,
        interrupts,
        package_dirs=args.package_dir,
    )
    print(format_summary(s))
    report_status(s, interrupts)
    return code


def _cmd_demo(args: argparse.Namespace, interrupts: Interrupts) -> int:
    from vffnull.resources import shipped_scenarios_folder

    check_folder_path(args.out)  # (Path("") would be the current folder)
    folder = Path(args.scenarios) if args.scenarios else shipped_scenarios_folder()
    names = ["paper_case1", "paper_case2", "panda_sphere"]
    rows = []
    worst = 0
    for name in names:
        path = folder / f"{name}.toml"
        code, s = _run_one(
            str(path),
            str(Path(args.out) / name),
            (),
            args.duration,
            True,
            True,
            False,
            False,
            interrupts,
        )
        report_status(s, interrupts)
        worst = max(worst, code)
        rows.append(s)
        if interrupts.received:
            break
    header = (
        f"{'scenario':<14} {'status':<9} {'final err [m]':>13} {'max err>settle':>14} "
        f"{'min clear [m]':>13} {'max|tau_e|':>10} {'leakage':>9} {'x real time':>11}"
    )
    print(header)
    print("-" * len(header))
    for s in rows:
        name = printable(s["scenario"])
        print(
            f"{name:<14} {s['status']:<9} {fmt(s['final_tracking_error_m']):>13} "
            f"{fmt(s['max_tracking_error_after_settle_m']):>14} "
            f"{fmt(s['min_clearance_m'], '.4f'):>13} {fmt(s['max_abs_field_torque_Nm']):>10} "
            f"{fmt(s['max_task_leakage'], '.1e'):>9} {fmt(s['real_time_factor'], '.1f'):>11}"
        )
    print()
    for s in rows:
        print(
            f"{printable(s['scenario'])}: {printable(s['out_dir'])}/ (summary.json, "
            "timeseries.npz, figures/, replay.html)"
        )
    return worst


def _cmd_bench(args: argparse.Namespace, interrupts: Interrupts) -> int:
    from vffnull.bench.command import run_bench

    return run_bench(args.robot, as_json=args.json, calls=args.calls)


def _cmd_sweep(args: argparse.Namespace, interrupts: Interrupts) -> int:
    from vffnull.app.sweep.command import sweep_command

    return sweep_command(args, interrupts)


def _cmd_survey(args: argparse.Namespace, interrupts: Interrupts) -> int:
    from vffnull.app.survey.command import survey_command

    return survey_command(args, interrupts)


def _cmd_scenarios(args: argparse.Namespace, interrupts: Interrupts) -> int:
    from vffnull.app.listing import format_shipped
    from vffnull.resources import compute_shipped

    print(format_shipped(compute_shipped()))
    return 0


def entry() -> int:
    """:func:`main` with the signal handlers kept until the process exits (a signal after the
    command is done changes nothing); the installed command's entry point is
    :func:`vffnull.app.entry.entry`, which installs them before importing this module."""
    return main(keep_handlers=True)


def main(
    argv: Sequence[str] | None = None,
    *,
    keep_handlers: bool = False,
    interrupts: Interrupts | None = None,
) -> int:
    """Run the ``vffnull`` command with ``argv`` (the process's arguments if None).

    Args:
        argv: The arguments, without the program name.
        keep_handlers: Leave the SIGINT and SIGTERM handlers in place when done, ignoring
            signals (for the process's own entry point, which exits right after).
        interrupts: Handlers already installed (by :func:`vffnull.app.entry.entry`, before
            this module was imported); None: installed now.
    """
    if interrupts is None:
        interrupts = Interrupts().install()  # first: Ctrl-C from now on ends in one line
    shown = warnings.showwarning
    unraisable = sys.unraisablehook

    def quiet_after_signals(info: Any) -> None:
        # an exception Python cannot raise (in a ctypes callback of numba's compiler, a
        # __del__) after a signal is the signal's echo: the one-line message says it all
        if not interrupts.received:
            unraisable(info)

    sys.unraisablehook = quiet_after_signals
    command = None
    try:
        handler = logging.StreamHandler()
        handler.setFormatter(OneLineFormatter())
        logging.basicConfig(level=logging.WARNING, handlers=[handler])
        warnings.showwarning = show_warning
        args = build_parser().parse_args(argv)
        command = args.command
        commands = {
            "inspect": _cmd_inspect,
            "run": _cmd_run,
            "demo": _cmd_demo,
            "bench": _cmd_bench,
            "sweep": _cmd_sweep,
            "scenarios": _cmd_scenarios,
            "survey": _cmd_survey,
        }
        if interrupts.received:  # (a signal while the modules loaded, its exception swallowed)
            raise Interrupted
        code = commands[command](args, interrupts)
        interrupts.finish()
        return code
    except VffnullError as exc:
        print(f"vffnull: error: {printable(exc)}", file=sys.stderr)
        return EXIT_USER_ERROR
    except (KeyboardInterrupt, SystemError, RuntimeError) as exc:
        # (a signal that lands in an import or in numba's compiler can surface as a
        # RuntimeError or SystemError that no longer chains to the KeyboardInterrupt)
        if not caused_by_interrupt(exc) and not interrupts.received:
            raise
        what = f" ({interrupts.signal_name})" if interrupts.signal_name else ""
        lost = ""
        if command in ("run", "demo"):
            lost = (
                " while its outputs were written (the unfinished set was removed)"
                if interrupts.aborted_writing
                else " before its outputs were written"
            )
        print(f"{line_break()}vffnull: interrupted{what}{lost}", file=sys.stderr)
        return interrupts.exit_code() or 130
    except BrokenPipeError:  # output piped into `head` and the like
        sys.stderr.close()
        return 0
    finally:
        interrupts.finish()
        warnings.showwarning = shown
        sys.unraisablehook = unraisable
        if not keep_handlers:
            interrupts.restore()


if __name__ == "__main__":
    sys.exit(entry())
