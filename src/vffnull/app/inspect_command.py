"""The ``vffnull inspect`` command: a robot's chain, joints, masses, frames and redundancy.

Without ``--tip`` it takes the end of the longest moving chain; without ``--task``, x, y, z, or
the directions the chain moves the tip along if it cannot move it along all three (the planar
arm: x, y), which a note on stderr says.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from vffnull.errors import VffnullError

__all__ = ["inspect_command"]


def _parse_locks(items: Sequence[str]) -> dict[str, float]:
    """``--lock JOINT=VALUE`` options as joint values [rad or m]."""
    out: dict[str, float] = {}
    for item in items:
        name, sep, value = item.partition("=")
        try:
            if not sep:
                raise ValueError
            number = float(value)
        except ValueError:
            raise VffnullError(f"--lock {item!r}: expected JOINT=VALUE with a number") from None
        if name in out and out[name] != number:
            raise VffnullError(
                f"--lock {name}: given twice ({out[name]:g} and {number:g}); give each joint once"
            )
        out[name] = number
    return out


def inspect_command(args: argparse.Namespace) -> int:
    """The ``vffnull inspect`` command (arguments as :mod:`vffnull.app.cli` parses them)."""
    from vffnull.model.example_robots import example_robot_names

    if args.list:
        if args.robot:
            raise VffnullError(
                f"inspect: --list lists every robot and takes no robot ({args.robot!r}): drop "
                "one of them"
            )
        print("\n".join(example_robot_names()))
        return 0
    if not args.robot:
        raise VffnullError("inspect: give a URDF path or a robot name (or --list)")
    if args.task is not None and not args.task.strip():
        raise VffnullError(
            "inspect: --task '' is empty; give distinct letters of 'xyz' (such as xy or xyz), "
            "or leave --task out"
        )
    from vffnull.model.inspection import compute_inspection, format_inspection
    from vffnull.model.robot import load_robot
    from vffnull.scenario.checks import package_folders

    dirs = [str(d) for d in package_folders(args.package_dir)]
    tip = args.tip
    if tip is None:
        from vffnull.model.inspection import compute_default_tip

        tip = compute_default_tip(args.robot, dirs)
    from vffnull.model.robot_checks import TaskDirectionsError

    locks = _parse_locks(args.lock)
    try:
        robot = load_robot(args.robot, tip, args.task or "xyz", locked=locks, package_dirs=dirs)
    except TaskDirectionsError as exc:
        if args.task is not None or not exc.moved or len(exc.moved) == 3:
            raise
        # no --task: the directions the chain moves (the planar arm's x, y)
        print(f"vffnull: note: task {exc.moved!r}, the directions the chain moves the tip "
              "along (--task to choose)", file=sys.stderr)  # fmt: skip
        robot = load_robot(args.robot, tip, exc.moved, locked=locks, package_dirs=dirs)
    print(format_inspection(compute_inspection(robot)))
    return 0
