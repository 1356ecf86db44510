"""Print the largest residual of each decomposition check, per robot.

The checks are those of ``tests/test_decomposition.py`` (the design note's checks 1-4 and the
smoothness of the basis along the planar path through q4 = 0), run on the same seeded random
states (``tests/conftest.py``), so the numbers are the ones the tests assert. For the
"eq. 14 as printed" row the smallest residual is shown: that check must fail everywhere.

Usage::

    .venv/bin/python scripts/residuals.py [--states N] [--robots planar panda spatial]

Exits with status 1 if a residual breaks its bound.
"""

from __future__ import annotations

import argparse
import importlib.util
import sys
import time
from pathlib import Path
from types import ModuleType

ROOT = Path(__file__).resolve().parent.parent
TESTS = ROOT / "tests"


def load(name: str, path: Path) -> ModuleType:
    """Import a file as a module (the tests folder is not a package)."""
    spec = importlib.util.spec_from_file_location(name, path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


def main(argv: list[str] | None = None) -> int:
    """Compute and print the table; return the exit status."""
    fixtures = load("vffnull_test_conftest", TESTS / "conftest.py")
    checks = load("vffnull_test_decomposition", TESTS / "test_decomposition.py")
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--states", type=int, default=checks.N_STATES, help="states per robot")
    parser.add_argument(
        "--robots", nargs="+", default=list(fixtures.ROBOT_NAMES), choices=fixtures.ROBOT_NAMES
    )
    args = parser.parse_args(argv)

    start = time.perf_counter()
    for name in args.robots:
        robot = fixtures.load_case(name)
        for state in fixtures.random_states(robot, args.states, name):
            for check, value in checks.state_residuals(robot, state.q, state.v, state.tau).items():
                checks.record(check, name, value)
        if name == "planar":
            for check, value in checks.path_residuals(robot).items():
                checks.record(check, name, value)
    elapsed = time.perf_counter() - start

    bounds = {**checks.CHECKS, **checks.PATH_CHECKS}
    print(f"largest residual of each check, {args.states} seeded random states per robot")
    print(checks.residual_table(checks.RESIDUALS, args.robots, bounds))
    print(f"({elapsed:.1f} s)")
    broken = [
        f"{check} on {robot}: {value:.3e}"
        for check, row in checks.RESIDUALS.items()
        for robot, value in row.items()
        if not (value < bounds[check][1] if bounds[check][0] == "max" else value > bounds[check][1])
    ]
    for line in broken:
        print(f"BOUND BROKEN: {line}", file=sys.stderr)
    return 1 if broken else 0


if __name__ == "__main__":
    sys.exit(main())
