"""The argument parser of the ``vffnull`` command line (the commands are
:mod:`vffnull.app.cli`'s)."""

from __future__ import annotations

import argparse
import math
import re
import sys

from vffnull.app.report import EXIT_USER_ERROR
from vffnull.app.terminal import printable

__all__ = ["build_parser", "seconds"]


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # type: ignore[override]
        self.print_usage(sys.stderr)
        self.exit(EXIT_USER_ERROR, f"vffnull: error: {message}\n")


_PKG_HELP = (
    "a folder where the URDF's mesh paths (package://, relative) are looked up first; "
    "repeatable (a scenario's robot.package_dirs come after)"
)


#: a number as a scenario writes it: digits, an optional fraction and exponent (Python's own
#: float() also takes "1_0", other scripts' digits and "inf", which a mistyped --duration
#: should not silently become)
_NUMBER = re.compile(r"[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?", re.ASCII)


def seconds(text: str) -> float:
    """A --duration: a plain decimal number > 0 [s] (argparse names the option when it
    fails)."""
    value = float(text) if _NUMBER.fullmatch(text.strip()) else math.nan
    if not (math.isfinite(value) and value > 0.0):  # (1e400 reads as inf, 1e-400 as 0)
        raise argparse.ArgumentTypeError(
            f"expected a number of seconds > 0 such as 2 or 0.5, found {printable(repr(text))}"
        )
    return value


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="vffnull",
        description="Torque control of redundant arms: task tracking, null-space impedance and "
        "a virtual force field against moving obstacles.",
    )
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    p = sub.add_parser("inspect", help="describe a robot's controlled chain")
    p.add_argument(
        "robot", nargs="?", help="a URDF path or a robot name (shipped or of example-robot-data)"
    )
    p.add_argument("--tip", help="tip frame (default: the end of the longest moving chain)")
    p.add_argument(
        "--task",
        default=None,
        help="controlled tip components, e.g. xy (default xyz, or the directions the chain moves)",
    )
    p.add_argument(
        "--lock",
        action="append",
        default=[],
        metavar="JOINT=VALUE",
        help="hold a joint at VALUE [rad or m] (repeatable)",
    )
    p.add_argument("--package-dir", action="append", default=[], metavar="DIR", help=_PKG_HELP)
    p.add_argument("--list", action="store_true", help="list the robots example-robot-data ships")

    p = sub.add_parser("run", help="simulate a scenario file")
    p.add_argument("scenario", help="a scenario TOML file or a shipped scenario's name")
    p.add_argument("--out", help="output folder (default: out/<name>/)")
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        dest="overrides",
        help="override a scenario key, e.g. field.gamma=0.1 (repeatable)",
    )
    p.add_argument("--duration", type=seconds, help="simulated time [s] (overrides the file)")
    p.add_argument("--no-plots", action="store_true", help="do not write figures")
    p.add_argument("--no-replay", action="store_true", help="do not write replay.html")
    p.add_argument("--live", action="store_true", help="show the run live in meshcat")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--package-dir", action="append", default=[], metavar="DIR", help=_PKG_HELP)

    p = sub.add_parser("demo", help="run the shipped scenarios and print their metrics")
    p.add_argument("--out", default="out", help="output folder (default: out/)")
    p.add_argument("--duration", type=seconds, help="cap every run at this simulated time [s]")
    p.add_argument("--scenarios", default=None, help="folder of scenarios (default: shipped)")

    p = sub.add_parser("bench", help="time the controller step and the simulator")
    p.add_argument(
        "--robot",
        default="all",
        choices=["planar_4dof", "panda", "all"],
        help="which robot's scenario to time (default: all)",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--calls", type=int, default=10000, help="timed calls per measurement (10000)")

    p = sub.add_parser("sweep", help="many runs of one scenario (grid, random), resumable")
    p.add_argument("sweep", nargs="?", help="a sweep TOML file or a shipped sweep's name")
    p.add_argument("--out", help="output folder (default: out/<sweep file name>/)")
    p.add_argument("--workers", type=int, help="processes (default: the number of cores)")
    ray_help = "run on Ray: a local instance, or the cluster at ADDRESS (vffnull[ray])"
    p.add_argument("--ray", nargs="?", const="", metavar="ADDRESS", help=ray_help)
    p.add_argument("--force", action="store_true", help="replace another sweep in --out")
    p.add_argument("--plots", action="store_true", help="write each run's figures")
    p.add_argument("--replay", action="store_true", help="write each run's replay.html")
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")
    p.add_argument("--package-dir", action="append", default=[], metavar="DIR", help=_PKG_HELP)

    p = sub.add_parser("survey", help="every arm chain's avoidance with the field on and off")
    p.add_argument("--robots", help="robots (names or URDFs, ROBOT:TIP for one chain), a,b,c "
                   "(default: every robot of example-robot-data)")  # fmt: skip
    p.add_argument("--duration", type=seconds, help="simulated time of each run [s] (6)")
    p.add_argument(
        "--meshes",
        default="convex_hull",
        choices=["convex_hull", "exact"],
        help="field.meshes of each run (default: convex_hull)",
    )
    p.add_argument(
        "--arms", default="all", choices=["all", "first"], help="chains per robot (default: all)"
    )
    p.add_argument("--jobs", type=int, default=1, help="local processes (1)")
    p.add_argument("--out", help="write survey.md and survey.json into this folder")
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")
    p.add_argument("--package-dir", action="append", default=[], metavar="DIR", help=_PKG_HELP)

    sub.add_parser("scenarios", help="list the shipped scenarios, sweeps and robots")
    return parser
