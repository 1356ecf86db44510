"""Ctrl-C stops a sweep: a real ``vffnull sweep`` process gets SIGINT (or SIGTERM) once its first
run is written; the runs done stay, the workers stop, and the same command resumes the rest."""

from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from vffnull.app.sweep import EXIT_INTERRUPTED, run_sweep

SWEEP = """
scenario = "paper_case1"
duration = 2.0
[grid]
"field.gamma" = [0.01, 0.02, 0.03, 0.04, 0.05, 0.06, 0.07, 0.08]
"""


def _workers(pid: int) -> list[int]:
    """The pool's worker processes of ``pid``: its children spawned by multiprocessing."""
    out = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
                command = (entry / "cmdline").read_bytes()
            except OSError:
                continue
            if int(fields[1]) == pid and b"spawn_main" in command:
                out.append(int(entry.name))
    return out


def _alive(pid: int) -> bool:
    try:
        return " Z " not in Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False


@pytest.mark.parametrize(
    ("signum", "code"), [(signal.SIGINT, EXIT_INTERRUPTED), (signal.SIGTERM, 128 + signal.SIGTERM)]
)
def test_a_signal_stops_the_sweep_and_a_rerun_resumes(
    tmp_path: Path, signum: signal.Signals, code: int
) -> None:
    sweep = tmp_path / "sweep.toml"
    sweep.write_text(SWEEP)
    out = tmp_path / "out"
    args = [sys.executable, "-m", "vffnull.app.cli", "sweep", str(sweep), "--out", str(out)]
    proc = subprocess.Popen(
        [*args, "--workers", "1"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    first = out / "runs" / "0000" / "summary.json"
    workers: list[int] = []
    try:
        deadline = time.monotonic() + 300  # a bound on the wait, not a timing check
        while not first.exists() and proc.poll() is None and time.monotonic() < deadline:
            workers = _workers(proc.pid) or workers
            time.sleep(0.02)
        assert first.exists(), "the first run was never written"
        proc.send_signal(signum)
        stdout, stderr = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == code, stderr
    assert "Traceback" not in stderr, stderr
    assert "sweep interrupted" in stderr and "again to resume" in stderr
    assert "sweep: 8 runs" in stdout and "pending" in stdout
    done = sorted(p.name for p in (out / "runs").iterdir() if not p.name.startswith("."))
    assert 1 <= len(done) < 8, done
    assert not [p for p in (out / "runs").iterdir() if p.name.startswith(".")]  # no half run
    assert workers
    deadline = time.monotonic() + 30  # terminated workers may take a moment to exit
    while any(_alive(pid) for pid in workers) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not [pid for pid in workers if _alive(pid)]  # the pool's workers are gone
    with (out / "sweep.csv").open() as fh:
        statuses = [row["status"] for row in csv.DictReader(fh)]
    assert statuses.count("ok") == len(done) and statuses.count("pending") == 8 - len(done)
    stamps = {name: (out / "runs" / name / "summary.json").stat().st_mtime_ns for name in done}

    again = run_sweep(sweep, out, workers=2, stream=None)
    assert again.code == 0 and again.skipped == len(done)
    assert [r["status"] for r in again.rows] == ["ok"] * 8
    for name, stamp in stamps.items():
        assert (out / "runs" / name / "summary.json").stat().st_mtime_ns == stamp
    record = json.loads((out / "sweep.json").read_text())
    assert record["counts"] == {"ok": 8}
    assert os.path.getsize(out / "sweep.png") > 0


def test_a_signal_swallowed_while_loading_stops_the_sweep_before_anything_is_written(
    tmp_path: Path,
) -> None:
    """A SIGINT whose exception an import swallowed (the command's handlers recorded it):
    the sweep stops before it writes anything, as a run stops before its first tick."""
    import signal

    from vffnull.app.interrupts import Interrupted, Interrupts

    sweep = tmp_path / "s.toml"
    sweep.write_text('scenario = "paper_case1"\nduration = 0.05\n[grid]\n"field.gamma" = [0.05]\n')
    interrupts = Interrupts()
    interrupts.received.append(signal.SIGINT)
    with pytest.raises(Interrupted):
        run_sweep(sweep, tmp_path / "o", workers=1, stream=None, interrupts=interrupts)
    assert not (tmp_path / "o").exists()
    assert (
        run_sweep(sweep, tmp_path / "o", workers=1, stream=None, interrupts=Interrupts()).code == 0
    )


def test_workers_exit_when_their_sweep_is_killed(tmp_path: Path) -> None:
    """SIGKILL leaves the sweep no chance to stop its workers: they notice their parent is
    gone and exit (within a few seconds) instead of idling on."""
    sweep = tmp_path / "sweep.toml"
    sweep.write_text(SWEEP)
    args = [sys.executable, "-m", "vffnull", "sweep", str(sweep), "--out", str(tmp_path / "o")]
    proc = subprocess.Popen(
        [*args, "--workers", "2"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
    )
    workers: list[int] = []
    try:
        deadline = time.monotonic() + 300  # a bound on the wait, not a timing check
        while len(workers) < 2 and proc.poll() is None and time.monotonic() < deadline:
            workers = [pid for pid in _workers(proc.pid) if _alive(pid)]
            time.sleep(0.05)
        assert len(workers) >= 2, "the pool never started"
        proc.kill()
        proc.wait()
        deadline = time.monotonic() + 30
        while any(_alive(pid) for pid in workers) and time.monotonic() < deadline:
            time.sleep(0.1)
        left = [pid for pid in workers if _alive(pid)]
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    for pid in left:
        os.kill(pid, signal.SIGKILL)
    assert not left, "workers outlived their sweep"
