"""Every script in examples/ runs (0.5 s of its default scenario, from an empty folder) and
prints what its docstring says it shows.

The scripts are found with a glob, and each needs a check of its output in :data:`CHECKS`: a
new example without one fails :func:`test_every_example_has_a_check`. An example that needs
an optional extra (:data:`EXTRAS`) fails with a line saying how to install it, never skips.
"""

from __future__ import annotations

import importlib.util
import re
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = sorted((ROOT / "examples").glob("*.py"))
DURATION = "0.5"  # [s] simulated by each example
NUMBER = r"[-+]?\d+(?:\.\d*)?(?:e[-+]?\d+)?"


def _row(stdout: str, label: str) -> list[float]:
    """The numbers on the line that starts with ``label``."""
    for line in stdout.splitlines():
        if line.startswith(label):
            return [float(x) for x in re.findall(NUMBER, line[len(label) :])]
    raise AssertionError(f"no line starting with {label!r} in:\n{stdout}")


def _check_own_loop(stdout: str) -> None:
    assert stdout.startswith(f"paper_case1, {DURATION} s at 1000 Hz: own loop vs vffnull's")
    for label in ("final tip error [m]", "min clearance [m]", "max |tau| [N m]"):
        own, theirs = _row(stdout, label)
        assert own == pytest.approx(theirs, rel=1e-12, abs=0.0), label
    (worst,) = _row(stdout, "largest relative difference")
    assert worst <= 1e-12
    tip, clearance, _ = (_row(stdout, label)[0] for label in ("final", "min", "max"))
    assert 0.0 < tip < 0.1 and clearance > 0.5  # 0.5 s of case 1: converging, disk far


def _check_custom_term(stdout: str) -> None:
    assert stdout.startswith(f"paper_case1, {DURATION} s; spring on joint2 toward 0.6 rad")
    without, with_ = (line.split() for line in stdout.splitlines()[2:4])
    assert (without[:2], with_[:2]) == (["without", "ok"], ["with", "ok"])
    angle_without, error_without, leak_without = map(float, without[2:])
    angle_with, error_with, leak_with = map(float, with_[2:])
    assert angle_with - angle_without > 0.1  # the spring moved joint2 toward 0.6 rad
    assert abs(error_with - error_without) < 1e-3  # the tip did not follow it
    assert max(leak_with, leak_without) < 1e-9
    (moved,) = _row(stdout, "the spring moved joint2 by")[:1]
    assert moved == pytest.approx(angle_with - angle_without, abs=2e-4)


def _check_mujoco_plant(stdout: str) -> None:
    assert stdout.startswith(f"paper_case1, {DURATION} s at 1000 Hz: MuJoCo vs vffnull's plant")
    for label in ("final tip error [m]", "min clearance [m]", "max |tau| [N m]"):
        mujoco, pinocchio, difference = _row(stdout, label)
        assert abs(mujoco - pinocchio) <= 1e-9 and difference <= 1e-9, label
    assert _row(stdout, "max |q difference|")[0] <= 1e-9


CHECKS: dict[str, Callable[[str], None]] = {
    "own_loop.py": _check_own_loop,
    "custom_term.py": _check_custom_term,
    "mujoco_plant.py": _check_mujoco_plant,
}
EXTRAS = {"mujoco_plant.py": ("mujoco", "mujoco")}  # script -> (module, vffnull extra)


def test_every_example_has_a_check() -> None:
    names = {p.name for p in EXAMPLES}
    assert {"own_loop.py", "custom_term.py"} <= names
    missing = sorted(names - set(CHECKS))
    assert not missing, f"add a check of what {missing} print to CHECKS in {__file__}"


@pytest.mark.parametrize("path", EXAMPLES, ids=[p.name for p in EXAMPLES])
def test_example_runs_and_prints_what_it_shows(path: Path, tmp_path: Path) -> None:
    if path.name in EXTRAS:
        module, extra = EXTRAS[path.name]
        if importlib.util.find_spec(module) is None:
            pytest.fail(
                f"examples/{path.name} needs {module}: install the extra with "
                f"pip install -e '.[{extra}]' (make install does)"
            )
    proc = subprocess.run(
        [sys.executable, str(path), "--duration", DURATION],
        cwd=tmp_path,  # an empty folder: the scenarios are found by name
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "Traceback" not in proc.stderr, proc.stderr
    CHECKS[path.name](proc.stdout)
    assert not list(tmp_path.iterdir()), "an example wrote files into its working folder"


@pytest.mark.parametrize("path", EXAMPLES, ids=[p.name for p in EXAMPLES])
def test_example_says_a_mistake_in_one_line(path: Path, tmp_path: Path) -> None:
    """A scenario name that is not one: one error line naming the script, exit 1, no traceback
    (for custom_term.py also a joint that is not one)."""
    mistakes = [["--scenario", "no_such_scenario"]]
    if path.name == "custom_term.py":
        mistakes.append(["--joint", "jointX"])
    for args in mistakes:
        proc = subprocess.run(
            [sys.executable, str(path), "--duration", DURATION, *args],
            cwd=tmp_path,
            capture_output=True,
            text=True,
            timeout=600,
            check=False,
        )
        assert proc.returncode == 1 and "Traceback" not in proc.stderr, proc.stderr
        assert proc.stderr.startswith(f"{path.name}: error: "), proc.stderr
        assert len(proc.stderr.strip().splitlines()) == 1, proc.stderr
