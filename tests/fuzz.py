"""Helpers of the fuzz suites (tests/test_fuzz_*.py): run ``vffnull`` as a careless or hostile
user would, then check what it printed and what it left on disk.

Every case runs ``vffnull`` in a subprocess under a wall-clock limit and an address-space limit
(:data:`MEMORY_LIMIT`), so that a hang or a runaway allocation fails the case instead of the
suite. :func:`check_outputs` holds a folder to the promise of :mod:`vffnull.app.outputs`: either
nothing of a run, or one complete set that its summary lists (strict JSON, every listed file
with its size and hash, an npz that loads, no temporary file, no file of another set).
"""

from __future__ import annotations

import hashlib
import json
import os
import resource
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = ROOT / "scenarios"
CASE1 = SCENARIOS / "paper_case1.toml"
MEMORY_LIMIT = 4 << 30
"""Address space a case may use [bytes] (a run of panda_sphere needs about 2 GB of it)."""

OUTPUT_NAMES = ("summary.json", "timeseries.npz", "replay.html")
"""The files of a set at the folder's top (figures/*.png besides)."""

# lines vffnull may print on stderr besides its one error line
_NOTICES = ("vffnull: compiling", "usage:", "                ")


def _limits() -> None:  # runs in the child, before exec
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY_LIMIT, MEMORY_LIMIT))


def command(*args: str) -> list[str]:
    """The ``vffnull`` command line with these arguments (``python -m vffnull``: the
    installed command's entry point, :func:`vffnull.app.entry.entry`)."""
    return [sys.executable, "-m", "vffnull", *args]


def run(
    *args: str, cwd: Path, timeout: float = 120.0, env: dict[str, str] | None = None
) -> subprocess.CompletedProcess[str]:
    """Run ``vffnull ARGS`` to its end (fails the test on a timeout), text decoded leniently."""
    return subprocess.run(
        command(*args),
        cwd=cwd,
        capture_output=True,
        text=True,
        errors="backslashreplace",
        timeout=timeout,
        check=False,
        preexec_fn=_limits,
        env=env,
    )


def assert_no_traceback(proc: subprocess.CompletedProcess[str] | tuple[str, str]) -> None:
    """Neither output holds a Python traceback or an uncaught error's name."""
    if isinstance(proc, tuple):
        out, err = proc
    else:
        out, err = proc.stdout, proc.stderr
        assert proc.returncode >= 0, f"killed by signal {-proc.returncode}:\n{err[-2000:]}"
    for text in (out, err):
        assert "Traceback" not in text, text[-3000:]
        for name in ("MemoryError", "RecursionError", "OverflowError", "Segmentation fault"):
            assert name not in text, text[-3000:]


def assert_user_error(proc: subprocess.CompletedProcess[str], *fragments: str) -> str:
    """Exit 2 with exactly one ``vffnull: error:`` line (and no other message); returns it."""
    assert_no_traceback(proc)
    assert proc.returncode == 2, (proc.returncode, proc.stderr[-2000:])
    lines = [line for line in proc.stderr.splitlines() if line.strip()]
    errors = [line for line in lines if line.startswith("vffnull: error:")]
    others = [line for line in lines if not line.startswith(("vffnull: error:", *_NOTICES))]
    assert len(errors) == 1 and not others, proc.stderr[-2000:]
    for fragment in fragments:
        assert fragment in errors[0], (fragment, errors[0])
    return errors[0]


def _strict_json(text: str) -> object:
    def refuse(value: str) -> object:
        raise AssertionError(f"summary.json holds {value}: not strict JSON")

    return json.loads(text, parse_constant=refuse)


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _output_files(folder: Path) -> set[str]:
    """The files in ``folder`` that a vffnull set could hold."""
    found = {name for name in OUTPUT_NAMES if os.path.lexists(folder / name)}
    figures = folder / "figures"
    if figures.is_dir() and not figures.is_symlink():
        found |= {f"figures/{p.name}" for p in figures.glob("*.png")}
    return found


def check_outputs(folder: Path) -> dict | None:
    """What a run left in ``folder``: None for nothing, else the summary of a complete set.

    Fails the test on a temporary file, a file of a set that no summary lists, a summary that
    is not strict JSON, a listed file that is missing or differs in size or hash, an npz that
    does not load, or a replay page that is cut short.
    """
    if not folder.exists():
        return None
    temps = [p for p in folder.rglob("*") if p.name.endswith(".tmp") and p.name.startswith(".")]
    assert not temps, f"temporary files left: {temps}"
    present = _output_files(folder)
    summary_path = folder / "summary.json"
    if not summary_path.exists():
        assert not present, f"files of a set without its summary: {sorted(present)}"
        return None
    assert not summary_path.is_symlink()
    summary = _strict_json(summary_path.read_text(encoding="utf-8"))
    assert isinstance(summary, dict) and summary.get("status") in (
        "ok",
        "diverged",
        "failed",
        "interrupted",
    )
    manifest = summary["manifest"]
    assert summary["files"] == ["summary.json", *manifest]
    listed = {}
    for name, entry in manifest.items():
        path = folder / name
        assert path.is_file() and not path.is_symlink(), f"listed file missing: {path}"
        assert path.stat().st_size == entry["bytes"], f"{path}: size differs from the summary"
        assert _sha256(path) == entry["sha256"], f"{path}: content differs from the summary"
        listed[name] = path
    extra = present - set(listed) - {"summary.json"}
    assert not extra, f"files of another set beside the summary: {sorted(extra)}"
    assert "timeseries.npz" in listed, "a set without its time series"
    with np.load(listed["timeseries.npz"], allow_pickle=False) as npz:
        arrays = {key: npz[key] for key in npz.files}
    n = len(arrays["t"])
    assert n >= 1 and all(arrays[k].shape[0] == n for k in ("q", "v", "tau", "x", "x_ref"))
    if "replay.html" in listed:
        assert listed["replay.html"].read_text(encoding="utf-8").rstrip().endswith("</html>")
    return summary


class Running:
    """A ``vffnull`` subprocess whose stderr is read as it comes (to time a signal).

    Args:
        args: The arguments of ``vffnull``.
        cwd: Its working folder.
        limit_memory: Cap its address space (Ray, which reserves far more, cannot start so).
    """

    def __init__(self, *args: str, cwd: Path, limit_memory: bool = True) -> None:
        self.proc = subprocess.Popen(
            command(*args),
            cwd=cwd,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            preexec_fn=_limits if limit_memory else None,
            env=dict(os.environ, PYTHONUNBUFFERED="1"),
        )
        self._err = bytearray()
        self._out = bytearray()
        self._threads = [
            threading.Thread(target=self._pump, args=(self.proc.stderr, self._err), daemon=True),
            threading.Thread(target=self._pump, args=(self.proc.stdout, self._out), daemon=True),
        ]
        for thread in self._threads:
            thread.start()

    @staticmethod
    def _pump(stream, into: bytearray) -> None:  # type: ignore[no-untyped-def]
        while chunk := stream.read1(4096):
            into.extend(chunk)

    @property
    def stderr(self) -> str:
        """What it wrote on stderr so far."""
        return bytes(self._err).decode("utf-8", "backslashreplace")

    def wait_until(self, condition: Callable[[], bool], timeout: float = 120.0) -> None:
        """Poll ``condition`` every 5 ms; fail if the process ends or time runs out first."""
        deadline = time.monotonic() + timeout
        while not condition():
            assert self.proc.poll() is None, f"vffnull ended first:\n{self.stderr[-2000:]}"
            assert time.monotonic() < deadline, "the awaited moment did not come"
            time.sleep(0.005)

    def signal(self, signum: int, times: int = 1, gap: float = 0.05) -> None:
        """Send a signal ``times`` times, ``gap`` seconds apart."""
        for i in range(times):
            if i:
                time.sleep(gap)
            if self.proc.poll() is None:
                self.proc.send_signal(signum)

    def finish(self, timeout: float = 120.0) -> tuple[int, str, str]:
        """Wait for the end: (exit code, stdout, stderr); kills it after ``timeout``."""
        try:
            code = self.proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
            raise AssertionError(f"vffnull hung:\n{self.stderr[-2000:]}") from None
        for thread in self._threads:
            thread.join(timeout=10)
        out = bytes(self._out).decode("utf-8", "backslashreplace")
        return code, out, self.stderr


def scenario_text(**replace: str) -> str:
    """The text of paper case 1 with some ``key = value`` lines replaced (first occurrence)."""
    lines = CASE1.read_text(encoding="utf-8").splitlines()
    for key, value in replace.items():
        for i, line in enumerate(lines):
            if line.split("=")[0].strip() == key:
                lines[i] = f"{key} = {value}"
                break
        else:
            raise KeyError(key)
    return "\n".join(lines) + "\n"


def write_case1(folder: Path, text: str | None = None, name: str = "case.toml") -> Path:
    """A scenario file in ``folder`` (paper case 1's text by default: its URDF, a bare file
    name, is the shipped robot's wherever the copy is)."""
    text = CASE1.read_text(encoding="utf-8") if text is None else text
    path = folder / name
    path.write_text(text, encoding="utf-8")
    return path


def short_run_args(*extra: str, duration: str = "0.05") -> list[str]:
    """Arguments of a short, quick run of paper case 1 (no figures, no replay)."""
    return ["--duration", duration, "--no-plots", "--no-replay", "--quiet", *extra]


def ids(cases: Sequence[tuple]) -> list[str]:
    """Test ids: each case's first element."""
    return [str(c[0]) for c in cases]


def run_many(
    jobs: dict[str, tuple[Path, Sequence[str]]], *, timeout: float = 120.0
) -> dict[str, subprocess.CompletedProcess[str]]:
    """Run independent ``vffnull`` commands side by side, one per core (each as :func:`run`).

    Args:
        jobs: id -> (working folder, arguments of ``vffnull``).
        timeout: Wall-clock limit of each command [s].
    """
    from concurrent.futures import ThreadPoolExecutor

    workers = max(1, min(len(jobs), os.cpu_count() or 1))
    with ThreadPoolExecutor(max_workers=workers) as pool:
        futures = {
            key: pool.submit(run, *args, cwd=cwd, timeout=timeout)
            for key, (cwd, args) in jobs.items()
        }
        return {key: future.result() for key, future in futures.items()}
