"""The ``vffnull`` command line: inspect, run, demo, bench.

User mistakes (a bad file, field, frame or joint) print one line ``vffnull: error: ...`` on
stderr and exit with code 2, with no traceback.
"""

from __future__ import annotations

import argparse
import logging
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from vffnull.errors import VffnullError

__all__ = ["main"]

EXIT_USER_ERROR = 2
EXIT_DIVERGED = 3


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # type: ignore[override]
        self.print_usage(sys.stderr)
        self.exit(EXIT_USER_ERROR, f"vffnull: error: {message}\n")


def _build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="vffnull",
        description="Torque control of redundant arms: task tracking, null-space impedance and "
        "a virtual force field against moving obstacles.",
    )
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    p = sub.add_parser("inspect", help="describe a robot's controlled chain")
    p.add_argument("robot", nargs="?", help="a URDF path or an example-robot-data robot name")
    p.add_argument("--tip", help="tip frame (default: the last frame of the URDF)")
    p.add_argument("--task", default="xyz", help="controlled tip components, e.g. xy (xyz)")
    p.add_argument("--lock", action="append", default=[], metavar="JOINT=VALUE")
    p.add_argument("--package-dir", action="append", default=[], metavar="DIR")
    p.add_argument("--list", action="store_true", help="list the robots example-robot-data ships")

    p = sub.add_parser("run", help="simulate a scenario file")
    p.add_argument("scenario", help="a scenario TOML file")
    p.add_argument("--out", help="output folder (default: out/<name>/)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", dest="overrides")
    p.add_argument("--duration", type=float, help="simulated time [s] (overrides the file)")
    p.add_argument("--no-plots", action="store_true", help="do not write figures")
    p.add_argument("--no-replay", action="store_true", help="do not write replay.html")
    p.add_argument("--live", action="store_true", help="show the run live in meshcat")
    p.add_argument("--quiet", action="store_true", help="no progress bar")

    p = sub.add_parser("demo", help="run the shipped scenarios and print their metrics")
    p.add_argument("--out", default="out", help="output folder (default: out/)")
    p.add_argument("--duration", type=float, help="cap every run at this simulated time [s]")
    p.add_argument("--scenarios", default=None, help="folder of scenarios (default: shipped)")

    p = sub.add_parser("bench", help="time the controller step and the simulator")
    p.add_argument("--robot", default="all", choices=["planar_4dof", "panda", "all"])
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--calls", type=int, default=10000, help="timed calls per measurement")

    p = sub.add_parser("sweep", help="many runs of one scenario (grid, random), resumable")
    p.add_argument("sweep", nargs="?", help="a sweep TOML file")
    p.add_argument("--out", help="output folder (default: out/<sweep file name>/)")
    p.add_argument("--workers", type=int, help="processes (default: the number of cores)")
    ray_help = "run on Ray: a local instance, or the cluster at ADDRESS (vffnull[ray])"
    p.add_argument("--ray", nargs="?", const="", metavar="ADDRESS", help=ray_help)
    p.add_argument("--force", action="store_true", help="replace another sweep in --out")
    p.add_argument("--plots", action="store_true", help="write each run's figures")
    p.add_argument("--replay", action="store_true", help="write each run's replay.html")
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")
    return parser


def _parse_locks(items: Sequence[str]) -> dict[str, float]:
    out = {}
    for item in items:
        name, sep, value = item.partition("=")
        try:
            if not sep:
                raise ValueError
            out[name] = float(value)
        except ValueError:
            raise VffnullError(f"--lock {item!r}: expected JOINT=VALUE with a number") from None
    return out


def _cmd_inspect(args: argparse.Namespace) -> int:
    from vffnull.model.example_robots import example_robot_names

    if args.list:
        print("\n".join(example_robot_names()))
        return 0
    if not args.robot:
        raise VffnullError("inspect: give a URDF path or a robot name (or --list)")
    from vffnull.model.inspection import compute_inspection, format_inspection
    from vffnull.model.robot import load_robot

    tip = args.tip
    if tip is None:
        tip = _default_tip(args.robot, args.package_dir)
    robot = load_robot(
        args.robot, tip, args.task, locked=_parse_locks(args.lock), package_dirs=args.package_dir
    )
    print(format_inspection(compute_inspection(robot)))
    return 0


def _default_tip(source: str, package_dirs: Sequence[str]) -> str:
    """The last body frame of the full model: a guess for robots given without --tip."""
    import pinocchio as pin

    from vffnull.model.robot import resolve_urdf

    path = resolve_urdf(source, package_dirs)[0]
    try:
        model = pin.buildModelFromUrdf(str(path))
    except (RuntimeError, ValueError, OSError) as exc:
        raise VffnullError(f"{path}: Pinocchio rejected this URDF: {exc}") from exc
    bodies = [f.name for f in model.frames if f.type == pin.FrameType.BODY]
    return bodies[-1]


class _Progress:
    """A progress bar on stderr, shown once a run has lasted about a second."""

    def __init__(self, label: str, enabled: bool) -> None:
        self.label = label
        self.enabled = enabled and sys.stderr is not None
        self.start = time.perf_counter()
        self.last = 0.0
        self.shown = False

    def __call__(self, info: object) -> None:
        if not self.enabled:
            return
        now = time.perf_counter()
        if now - self.last < 0.2 or now - self.start < 1.0:
            return
        self.last = now
        k, n = info.k, max(info.n_ticks, 1)  # type: ignore[attr-defined]
        frac = k / n
        bar = "#" * int(30 * frac)
        eta = (now - self.start) * (1 - frac) / max(frac, 1e-9)
        sys.stderr.write(
            f"\r{self.label} [{bar:<30}] {100 * frac:5.1f}%  t = {info.t:6.2f} s  "  # type: ignore[attr-defined]
            f"eta {eta:5.1f} s"
        )
        sys.stderr.flush()
        self.shown = True

    def close(self) -> None:
        if self.shown:
            sys.stderr.write("\n")
            sys.stderr.flush()


def _run_one(
    path: str,
    out: str | None,
    overrides: Sequence[str],
    duration: float | None,
    plots: bool,
    replay: bool,
    live: bool,
    quiet: bool,
) -> tuple[int, dict]:
    from vffnull.app.runner import build_run, run_scenario
    from vffnull.scenario import load_scenario

    scenario = load_scenario(path, overrides)
    if duration is not None:
        scenario = scenario.with_duration(duration)
    out_dir = Path(out) if out else Path("out") / scenario.name
    _compile_notice()
    run = build_run(scenario)
    progress = _Progress(scenario.name, not quiet)
    callbacks: list[Callable[[Any], None]] = [progress]
    viewer = None
    try:
        if live:
            from vffnull.app.live_bridge import LiveBridge

            viewer = LiveBridge(run)
            callbacks.append(viewer.on_tick)

        def on_tick(info: Any) -> None:
            for cb in callbacks:
                cb(info)

        output = run_scenario(run, out_dir, plots=plots, replay=replay, on_tick=on_tick)
    finally:
        progress.close()
        if viewer is not None:
            viewer.close()
    s = output.summary
    return (0 if s["status"] == "ok" else EXIT_DIVERGED), s | {"out_dir": str(out_dir)}


def _compile_notice() -> None:
    """Say so on stderr when this run must first compile the step's numba kernels."""
    from vffnull.kernel.cache import cache_present

    if not cache_present():
        print(
            "vffnull: compiling the controller's numba kernels first (once; about 20-30 s, "
            "cached afterwards)",
            file=sys.stderr,
        )


def _cmd_run(args: argparse.Namespace) -> int:
    code, s = _run_one(
        args.scenario,
        args.out,
        args.overrides,
        args.duration,
        not args.no_plots,
        not args.no_replay,
        args.live,
        args.quiet,
    )
    print(_format_summary(s))
    if s["status"] != "ok":
        print(f"vffnull: run diverged: {s['error']}", file=sys.stderr)
    return code


def _fmt(x: object, spec: str = ".3g") -> str:
    return "-" if x is None else format(x, spec)


def _format_summary(s: dict) -> str:
    first = s.get("first_tick_wall_s") or 0.0
    compile_note = f" incl. {first:.1f} s of kernel loading" if first >= 1.0 else ""
    lines = [
        f"scenario {s['scenario']}: {s['status']}  ({s['robot']}, task {s['task']}, "
        f"{s['steps']} steps, {s['wall_time_s']:.1f} s wall{compile_note}, "
        f"x{_fmt(s['real_time_factor'])} real time)",
        f"  final tip error          {_fmt(s['final_tracking_error_m'])} m",
        f"  max tip error after {s['settle_time_s']:g} s "
        f"{_fmt(s['max_tracking_error_after_settle_m'])} m",
        f"  rms tip error            {_fmt(s['rms_tracking_error_m'])} m",
        f"  min clearance            {_fmt(s['min_clearance_m'])} m",
        f"  max |tau|, |tau_e|       {_fmt(s['max_abs_torque_Nm'])} N m, "
        f"{_fmt(s['max_abs_field_torque_Nm'])} N m",
        f"  max task leakage         {_fmt(s['max_task_leakage'])} m/s^2",
        f"  outputs in               {s['out_dir']}",
    ]
    return "\n".join(lines)


def _shipped_scenarios() -> Path:
    here = Path(__file__).resolve()
    for parent in here.parents:
        candidate = parent / "scenarios"
        if (candidate / "paper_case1.toml").is_file():
            return candidate
    raise VffnullError("the shipped scenarios/ folder was not found; pass --scenarios DIR")


def _cmd_demo(args: argparse.Namespace) -> int:
    folder = Path(args.scenarios) if args.scenarios else _shipped_scenarios()
    names = ["paper_case1", "paper_case2", "panda_sphere"]
    rows = []
    worst = 0
    for name in names:
        path = folder / f"{name}.toml"
        code, s = _run_one(
            str(path), str(Path(args.out) / name), (), args.duration, True, True, False, False
        )
        worst = max(worst, code)
        rows.append(s)
    header = (
        f"{'scenario':<14} {'status':<9} {'final err [m]':>13} {'max err>settle':>14} "
        f"{'min clear [m]':>13} {'max|tau_e|':>10} {'leakage':>9} {'x real time':>11}"
    )
    print(header)
    print("-" * len(header))
    for s in rows:
        print(
            f"{s['scenario']:<14} {s['status']:<9} {_fmt(s['final_tracking_error_m']):>13} "
            f"{_fmt(s['max_tracking_error_after_settle_m']):>14} "
            f"{_fmt(s['min_clearance_m'], '.4f'):>13} {_fmt(s['max_abs_field_torque_Nm']):>10} "
            f"{_fmt(s['max_task_leakage'], '.1e'):>9} {_fmt(s['real_time_factor'], '.1f'):>11}"
        )
    print()
    for s in rows:
        print(
            f"{s['scenario']}: {s['out_dir']}/ (summary.json, timeseries.npz, figures/, "
            "replay.html)"
        )
    return worst


def _cmd_bench(args: argparse.Namespace) -> int:
    from vffnull.bench.command import run_bench

    return run_bench(args.robot, as_json=args.json, calls=args.calls)


def _cmd_sweep(args: argparse.Namespace) -> int:
    from vffnull.app.sweep.command import sweep_command

    return sweep_command(args)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``vffnull`` command."""
    logging.basicConfig(level=logging.WARNING, format="vffnull: warning: %(message)s")
    args = _build_parser().parse_args(argv)
    commands = {
        "inspect": _cmd_inspect,
        "run": _cmd_run,
        "demo": _cmd_demo,
        "bench": _cmd_bench,
        "sweep": _cmd_sweep,
    }
    try:
        return commands[args.command](args)
    except VffnullError as exc:
        print(f"vffnull: error: {exc}", file=sys.stderr)
        return EXIT_USER_ERROR
    except KeyboardInterrupt:
        print("vffnull: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # output piped into `head` and the like
        sys.stderr.close()
        return 0


if __name__ == "__main__":
    sys.exit(main())
