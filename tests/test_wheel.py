"""vffnull from its wheel: built, installed into a fresh venv, run by name from an empty folder.

How the fresh venv gets its dependencies without downloading them again: the venv is created
from the interpreter that runs the tests (``python -m venv``, with the pip that Python bundles),
the wheel is installed into it with that pip (``--no-deps --no-index``, which also writes the
``vffnull`` console script with the venv's interpreter), and only then its site-packages gets
one ``.pth`` file that imports a small module, ``_vffnull_deps``: it adds the test
interpreter's site-packages (where ``make install`` put numpy, Pinocchio, numba, ...) at the
end of ``sys.path`` and runs their ``.pth`` files as :func:`site.addsitedir` would (Pinocchio's
``cmeel.pth`` needs that), except the editable install's ``__editable__*.pth``, which would put
this checkout's ``src/`` on the path. ``--system-site-packages`` is not enough: it gives the
base interpreter's site-packages, not those of the venv that ``make install`` filled.

The wheel is built from a copy of the files a build reads (``pyproject.toml``, ``README.md``,
``src/``, ``scenarios/``, ``robots/``; the links of ``src/vffnull/_data`` kept as links) with
``pip wheel --no-deps``: with ``--no-build-isolation`` when this interpreter's setuptools meets
the ``build-system`` requirement, otherwise in pip's isolated build environment (pip then gets
setuptools from its configured index, or its cache).

Every command runs as ``VENV/bin/vffnull ...`` in its own empty temporary folder, and the first
test checks that ``vffnull`` is imported from the fresh venv, not from this checkout.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest
from packaging.requirements import Requirement
from packaging.version import Version

ROOT = Path(__file__).resolve().parents[1]
BUILD_INPUTS = ("pyproject.toml", "README.md", "src", "scenarios", "robots")
TIMEOUT = 900  # [s] one command, the numba compilation of a fresh install included

DEPS_MODULE = '''"""Make the test interpreter's dependencies importable (tests/test_wheel.py)."""
import os, site, sys

DEPS = {deps!r}
sys.path.append(DEPS)
known = {{os.path.normcase(p) for p in sys.path}}
for name in sorted(os.listdir(DEPS)):
    if name.endswith(".pth") and not name.startswith("__editable__"):
        site.addpackage(DEPS, name, known)
'''


class FreshInstall:
    """A fresh venv with vffnull installed from its wheel.

    Attributes:
        python: The venv's interpreter.
        site_packages: Where the wheel went.
        wheel: The built wheel file.
    """

    def __init__(self, python: Path, site_packages: Path, wheel: Path) -> None:
        self.python, self.site_packages, self.wheel = python, site_packages, wheel

    def run(self, cwd: Path, *args: str) -> subprocess.CompletedProcess[str]:
        """``VENV/bin/vffnull ARGS`` in ``cwd``."""
        env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
        return subprocess.run(
            [str(self.python.parent / "vffnull"), *args],
            cwd=cwd,
            env=env,
            capture_output=True,
            text=True,
            timeout=TIMEOUT,
            check=False,
        )


def _ignore(folder: str, names: list[str]) -> set[str]:
    return {n for n in names if n in ("__pycache__", "build") or n.endswith((".egg-info", ".pyc"))}


def _build_wheel(work: Path) -> Path:
    source = work / "source"
    source.mkdir()
    for name in BUILD_INPUTS:
        if (ROOT / name).is_dir():
            shutil.copytree(ROOT / name, source / name, symlinks=True, ignore=_ignore)
        else:
            shutil.copy2(ROOT / name, source / name)
    cmd = [sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(work / "dist")]
    if _setuptools_is_enough():
        cmd.append("--no-build-isolation")
    proc = subprocess.run(
        [*cmd, str(source)], capture_output=True, text=True, timeout=TIMEOUT, check=False
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    (wheel,) = (work / "dist").glob("vffnull-*.whl")
    return wheel


def _setuptools_is_enough() -> bool:
    import tomllib

    requires = tomllib.loads((ROOT / "pyproject.toml").read_text())["build-system"]["requires"]
    try:
        import setuptools
    except ImportError:
        return False
    for text in requires:
        req = Requirement(text)
        if req.name == "setuptools" and Version(setuptools.__version__) not in req.specifier:
            return False
    return all(Requirement(t).name in ("setuptools", "wheel") for t in requires)


@pytest.fixture(scope="module")
def fresh(tmp_path_factory: pytest.TempPathFactory) -> FreshInstall:
    work = tmp_path_factory.mktemp("wheel")
    wheel = _build_wheel(work)
    venv = work / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True, timeout=TIMEOUT)
    python = venv / "bin" / "python"
    install = [str(python), "-m", "pip", "install", "--no-deps", "--no-index", "-q", str(wheel)]
    proc = subprocess.run(install, capture_output=True, text=True, timeout=TIMEOUT, check=False)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    purelib = subprocess.run(
        [str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
        capture_output=True,
        text=True,
        check=True,
    ).stdout.strip()
    site_packages = Path(purelib)
    deps = sysconfig.get_paths()["purelib"]
    (site_packages / "_vffnull_deps.py").write_text(DEPS_MODULE.format(deps=deps))
    (site_packages / "_vffnull_deps.pth").write_text("import _vffnull_deps\n")
    return FreshInstall(python, site_packages, wheel)


def _empty(tmp_path: Path, name: str) -> Path:
    folder = tmp_path / name
    folder.mkdir()
    return folder


def test_the_wheel_carries_the_scenarios_and_robots_and_is_what_runs(
    fresh: FreshInstall, tmp_path: Path
) -> None:
    import zipfile

    names = set(zipfile.ZipFile(fresh.wheel).namelist())
    for shipped in [*(ROOT / "scenarios").glob("*.toml"), *(ROOT / "robots").glob("*.urdf")]:
        assert f"vffnull/_data/{shipped.parent.name}/{shipped.name}" in names
    code = (
        "import json, sys, vffnull, vffnull.resources as r; "
        "print(vffnull.__file__); print(r.shipped_scenarios_folder()); "
        "print(r.find_shipped_robot('planar_4dof')); print(json.dumps(sys.path))"
    )
    proc = subprocess.run(
        [str(fresh.python), "-c", code],
        cwd=_empty(tmp_path, "where"),
        capture_output=True,
        text=True,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr
    module, scenarios, robot, path = proc.stdout.splitlines()
    assert Path(module) == fresh.site_packages / "vffnull" / "__init__.py"
    assert Path(scenarios) == (fresh.site_packages / "vffnull" / "_data" / "scenarios").resolve()
    assert Path(robot).is_relative_to(fresh.site_packages.resolve())
    source = [p for p in json.loads(path) if p and Path(p).resolve().is_relative_to(ROOT / "src")]
    assert not source, f"the checkout's src/ is on the fresh venv's path: {source}"


def test_scenarios_lists_what_ships(fresh: FreshInstall, tmp_path: Path) -> None:
    proc = fresh.run(_empty(tmp_path, "list"), "scenarios")
    assert proc.returncode == 0, proc.stderr
    for name in ("paper_case1", "paper_case2", "panda_sphere", "sweep_case1", "planar_4dof"):
        assert f"  {name} " in proc.stdout
    assert str(fresh.site_packages / "vffnull" / "_data" / "scenarios") in proc.stdout


def test_inspect_a_shipped_robot_by_name(fresh: FreshInstall, tmp_path: Path) -> None:
    proc = fresh.run(
        _empty(tmp_path, "inspect"), "inspect", "planar_4dof", "--tip", "ee", "--task", "xy"
    )
    assert proc.returncode == 0, proc.stderr
    assert "tip frame 'ee', task 'xy': m = 2, n = 4 joints, redundancy r = n - m = 2" in proc.stdout
    assert str(fresh.site_packages / "vffnull" / "_data" / "robots" / "planar_4dof.urdf") in (
        proc.stdout
    )


def test_run_a_shipped_scenario_by_name(fresh: FreshInstall, tmp_path: Path) -> None:
    folder = _empty(tmp_path, "run")
    proc = fresh.run(folder, "run", "paper_case1", "--duration", "1", "--quiet")
    assert proc.returncode == 0, proc.stderr
    out = folder / "out" / "paper_case1"
    summary = json.loads((out / "summary.json").read_text())
    assert (summary["scenario"], summary["status"], summary["duration_s"]) == (
        "paper_case1",
        "ok",
        1.0,
    )
    assert (out / "timeseries.npz").is_file() and (out / "replay.html").is_file()
    assert any((out / "figures").glob("*.png"))
    assert f"min clearance            {summary['min_clearance_m']:.3g} m" in proc.stdout


def test_demo(fresh: FreshInstall, tmp_path: Path) -> None:
    folder = _empty(tmp_path, "demo")
    proc = fresh.run(folder, "demo", "--duration", "1")
    assert proc.returncode == 0, proc.stderr
    rows = {line.split()[0]: line.split()[1] for line in proc.stdout.splitlines()[2:5]}
    assert rows == {"paper_case1": "ok", "paper_case2": "ok", "panda_sphere": "ok"}
    for name in rows:
        summary = json.loads((folder / "out" / name / "summary.json").read_text())
        assert summary["status"] == "ok" and summary["duration_s"] == 1.0
        assert (folder / "out" / name / "replay.html").stat().st_size > 100_000


def test_bench_by_robot_name(fresh: FreshInstall, tmp_path: Path) -> None:
    proc = fresh.run(
        _empty(tmp_path, "bench"), "bench", "--robot", "planar_4dof", "--calls", "20", "--json"
    )
    assert proc.returncode == 0, proc.stderr
    report = json.loads(proc.stdout)
    assert list(report["robots"]) == ["planar_4dof"]
    assert report["calls"] == 20
