"""``vffnull run``'s progress (vffnull.app.progress): a tqdm bar on a terminal, plain lines on a
pipe or in a file, nothing during the first second or with ``--quiet``.

The callback is fed simulated runs (``k``, ``n_ticks``, ``t`` as the simulator gives them) with
a fake clock, so that what it prints is known to the character; two real runs check the
command's stderr on a pipe and on a pseudo-terminal of 100 columns.
"""

from __future__ import annotations

import fcntl
import io
import itertools
import os
import pty
import re
import struct
import subprocess
import termios
from pathlib import Path
from types import SimpleNamespace

from fuzz import command, write_case1

from vffnull.app.progress import LINE_EVERY, RunProgress


class _Stream(io.StringIO):
    def __init__(self, terminal: bool) -> None:
        super().__init__()
        self.terminal = terminal

    def isatty(self) -> bool:
        return self.terminal


def _simulate(
    progress: RunProgress, clock: list[float], ticks: int, wall_per_tick: float, upto: int = -1
) -> None:
    """Feed ``progress`` the ticks 0..upto (all: -1) of a run of ``ticks`` ms ticks, the clock
    advancing ``wall_per_tick`` [s] a tick."""
    for k in range(ticks + 1 if upto < 0 else upto + 1):
        clock[0] = k * wall_per_tick
        progress(SimpleNamespace(k=k, n_ticks=ticks, t=k * 1e-3))


def _progress(terminal: bool, label: str = "case") -> tuple[RunProgress, _Stream, list[float]]:
    clock = [0.0]
    stream = _Stream(terminal)
    return RunProgress(label, True, stream, clock=lambda: clock[0]), stream, clock


def test_plain_lines_at_each_tenth_after_the_first_second() -> None:
    progress, stream, clock = _progress(terminal=False)
    _simulate(progress, clock, 20_000, 2e-4)  # 20 s at 5x real time: 4 s of wall-clock time
    progress.close()
    text = stream.getvalue()
    assert "\r" not in text
    lines = text.splitlines()
    # the first line once 1 s has passed (25 %: 30 % is then skipped as too close), then one
    # at each tenth (at the first tick checked past it, every 64 ticks), the last at 100 %
    assert lines[0] == "case:  25.3%  t = 5.06 of 20.00 s, 1 s elapsed, eta 3 s"
    percents = [float(re.search(r"(\d+\.\d)%", line).group(1)) for line in lines]  # type: ignore[union-attr]
    assert percents == [25.3, 40.0, 50.2, 60.2, 70.1, 80.0, 90.2, 100.0]
    assert lines[-1] == "case: 100.0%  t = 20.00 of 20.00 s, 4 s elapsed, eta 0 s"


def test_the_time_left_leaves_the_first_tick_out() -> None:
    """A first tick of 7 s (the kernels compiled), then 2e-4 s a tick: the time left is that
    of the ticks to come, not the first tick's 7 s spread over the run."""
    progress, stream, clock = _progress(terminal=False)
    for k in range(3001):
        clock[0] = 7.0 + k * 2e-4 if k else 0.0
        progress(SimpleNamespace(k=k, n_ticks=3000, t=k * 1e-3))
    first = stream.getvalue().splitlines()[0]
    assert first.startswith("case:   2.1%  t = 0.06 of 3.00 s, 7 s elapsed, eta 1 s"), first


def test_a_terminal_without_a_width_gets_plain_lines() -> None:
    """A pty that reports 0 columns (no window size set): tqdm would draw nothing there."""
    master, slave = pty.openpty()
    try:
        with os.fdopen(slave, "w", closefd=False) as tty:
            assert tty.isatty()
            assert not RunProgress("case", True, tty).terminal
            fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 100, 0, 0))
            assert RunProgress("case", True, tty).terminal
    finally:
        os.close(slave)
        os.close(master)


def test_plain_lines_at_least_every_minute() -> None:
    progress, stream, clock = _progress(terminal=False)
    _simulate(progress, clock, 10_000, 0.1)  # 10 s at 1/100 real time: 100 s a tenth
    times = [
        float(re.search(r"(\d+) s elapsed", line).group(1))
        for line in stream.getvalue().splitlines()
    ]  # type: ignore[union-attr]
    gaps = [b - a for a, b in itertools.pairwise(times)]
    assert times[0] < 1.0 + 6.4 and times[-1] == 1000.0
    assert max(gaps) <= LINE_EVERY + 6.4 and len(times) > 16  # 10 tenths and the minutes


def test_nothing_in_the_first_second_nor_when_disabled() -> None:
    for terminal in (False, True):
        progress, stream, clock = _progress(terminal)
        _simulate(progress, clock, 4_000, 2e-4)  # 0.8 s of wall-clock time
        progress.close()
        assert stream.getvalue() == ""
    stream = _Stream(terminal=True)
    quiet = RunProgress("case", False, stream, clock=lambda: 100.0)
    _simulate(quiet, [0.0], 4_000, 1.0)
    quiet.close()
    assert stream.getvalue() == ""


def test_bar_on_a_terminal_ends_at_the_run_end_with_a_newline() -> None:
    progress, stream, clock = _progress(terminal=True)
    _simulate(progress, clock, 20_000, 2e-4)
    progress.close()
    text = stream.getvalue()
    draws = text.rstrip("\n").split("\r")[1:]
    assert text.endswith("\n") and text.count("\n") == 1
    assert draws[0].startswith("case  25.3%|")
    assert draws[-1].startswith("case 100.0%|") and "| t = 20.00/20.00 s [" in draws[-1]
    assert "real time]" in draws[-1]
    # one redraw every 0.1 s of wall-clock time: about 30 in the 3 s after the first second
    assert 25 <= len(draws) <= 35


def test_bar_of_an_interrupted_run_stays_where_it_stopped() -> None:
    progress, stream, clock = _progress(terminal=True)
    _simulate(progress, clock, 20_000, 2e-4, upto=12_345)  # Ctrl-C at t = 12.345 s
    progress.close()
    last = stream.getvalue().rstrip("\n").split("\r")[-1]
    # its last redraw, less than 0.1 s of wall-clock time (500 ticks) before the stop
    assert last.startswith("case  61.1%|") and "| t = 12.22/20.00 s [" in last


def test_label_from_the_file_is_printed_escaped() -> None:
    progress, stream, clock = _progress(terminal=False, label="a\x1b]0;title\x07b")
    _simulate(progress, clock, 10_000, 2e-4)
    assert stream.getvalue().startswith("a\\x1b]0;title\\x07b:  ")


def _run_case1(tmp_path: Path, stderr: int) -> subprocess.Popen[bytes]:
    args = ("run", str(write_case1(tmp_path)), "--out", "o", "--duration", "20", "--no-plots")
    return subprocess.Popen(
        command(*args, "--no-replay"), cwd=tmp_path, stdout=subprocess.PIPE, stderr=stderr
    )


def test_run_on_a_pipe_prints_lines(tmp_path: Path) -> None:
    proc = _run_case1(tmp_path, subprocess.PIPE)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 0, err
    # (case 1 goes beyond the URDF's effort at t = 0: one warning line after the run)
    notes = ("vffnull: compiling", "vffnull: warning: the torque exceeded")
    lines = [ln for ln in err.decode().splitlines() if not ln.startswith(notes)]
    assert "\r" not in err.decode() and lines
    assert all(
        re.fullmatch(r"paper_case1: +\d+\.\d%  t = [\d.]+ of 20\.00 s, .*", ln) for ln in lines
    )
    assert lines[-1].startswith("paper_case1: 100.0%  t = 20.00 of 20.00 s")


def test_run_on_a_terminal_draws_a_bar(tmp_path: Path) -> None:
    master, slave = pty.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 100, 0, 0))
    proc = _run_case1(tmp_path, slave)
    os.close(slave)
    err = b""
    while True:
        try:
            chunk = os.read(master, 4096)
        except OSError:  # the child closed its end
            break
        if not chunk:
            break
        err += chunk
    os.close(master)
    proc.communicate(timeout=120)
    assert proc.returncode == 0, err
    text = "".join(
        line
        for line in err.decode().splitlines(keepends=True)
        if not line.startswith("vffnull: warning: the torque exceeded")  # (after the run)
    )
    draws = [d for d in text.split("\r") if d.strip() and "vffnull: compiling" not in d]
    assert len(draws) >= 2 and text.endswith("\r\n")  # the tty turns "\n" into "\r\n"
    assert all(len(d.rstrip("\n")) <= 100 for d in draws)  # fitted to the terminal's width
    assert draws[-1].startswith("paper_case1 100.0%|") and "t = 20.00/20.00 s" in draws[-1]
