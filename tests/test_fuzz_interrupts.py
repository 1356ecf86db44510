"""Fuzz: SIGINT (Ctrl-C) and SIGTERM sent to a real ``vffnull run`` at several moments.

While loading, nothing is written (and an earlier set in the folder stays whole); during the
simulation, the run stops and its data up to then is written as a complete set with status
``interrupted``; during the file writes, a first signal lets the set finish and a second one
aborts it, leaving no set and no half-written file. The exit code is 130 (SIGINT) or 143
(SIGTERM), that of the first signal. Every case checks the disk with ``check_outputs``.
"""

from __future__ import annotations

import contextlib
import re
import signal
import time
from pathlib import Path

import pytest
from fuzz import Running, assert_no_traceback, check_outputs, run, write_case1

INT, TERM = signal.SIGINT, signal.SIGTERM
CODE = {INT: 130, TERM: 143}
PROC = Path("/proc")


def _handlers_installed(r: Running) -> bool:
    """Whether the command catches SIGTERM yet (its handlers are installed with it)."""
    status = (PROC / str(r.proc.pid) / "status").read_text()
    caught = int(re.search(r"SigCgt:\s*([0-9a-f]+)", status).group(1), 16)  # type: ignore[union-attr]
    return bool(caught >> (signal.SIGTERM - 1) & 1)


def _progress(r: Running) -> float:
    """The last percentage the progress bar shows (-1 before it appears)."""
    found = re.findall(r"(\d+\.\d)%", r.stderr)
    return float(found[-1]) if found else -1.0


def _writing(folder: Path) -> bool:
    """The set is being written: its first file (or a temporary file) is there."""
    return folder.is_dir() and any(
        p.name == "timeseries.npz" or p.name.endswith(".tmp") for p in folder.iterdir()
    )


def _start(tmp_path: Path, *args: str) -> Running:
    return Running("run", str(write_case1(tmp_path)), "--out", "o", *args, cwd=tmp_path)


def _end(r: Running, expected_code: int) -> tuple[str, str]:
    code, out, err = r.finish()
    assert_no_traceback((out, err))
    assert code == expected_code, err[-2000:]
    return out, err


@pytest.fixture(autouse=True)
def _linux_proc() -> None:
    if not (PROC / "self" / "status").exists():
        pytest.skip("needs /proc to time the signals")


@pytest.mark.parametrize("sig", [INT, TERM], ids=["SIGINT", "SIGTERM"])
def test_signal_while_loading_writes_nothing(tmp_path: Path, sig: int) -> None:
    r = _start(tmp_path, "--duration", "60")
    r.wait_until(lambda: _handlers_installed(r))
    r.signal(sig)
    _, err = _end(r, CODE[sig])
    assert "interrupted" in err
    assert check_outputs(tmp_path / "o") is None
    assert not (tmp_path / "o").exists()


def test_signal_while_the_command_is_imported_ends_in_one_line(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The entry point installs its handlers before it imports the command's modules (about
    a second): a Ctrl-C then is one line and exit 130, not an import's traceback."""
    monkeypatch.setenv("PYTHONPROFILEIMPORTTIME", "1")  # (each import, as it ends, on stderr)
    r = _start(tmp_path, "--duration", "60")
    r.wait_until(lambda: _handlers_installed(r))
    r.signal(INT)
    importing = not re.search(r"\|\s*vffnull\.app\.cli\s*$", r.stderr, re.M)
    _, err = _end(r, CODE[INT])
    assert importing  # (the signal was sent before the command's module was imported)
    assert "vffnull: interrupted (SIGINT) while starting" in err
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("sig", [INT, TERM], ids=["SIGINT", "SIGTERM"])
@pytest.mark.parametrize("when", [0.0, 50.0], ids=["early", "midway"])
def test_signal_during_the_simulation_keeps_its_data(tmp_path: Path, sig: int, when: float) -> None:
    r = _start(tmp_path, "--duration", "40")
    r.wait_until(lambda: _progress(r) > when)
    r.signal(sig)
    _, err = _end(r, CODE[sig])
    summary = check_outputs(tmp_path / "o")
    assert summary is not None and summary["status"] == "interrupted"
    assert 0.0 < summary["simulated_s"] < 40.0
    # the tick at simulated_s was computed, or interrupted (then not counted)
    assert summary["steps"] - round(summary["simulated_s"] * 1000) in (0, 1)
    assert {"replay.html", "figures/summary.png"} <= set(summary["files"])
    assert f"t = {summary['simulated_s']:.3f} s" in err


@pytest.mark.parametrize("sig", [INT, TERM], ids=["SIGINT", "SIGTERM"])
def test_one_signal_during_the_writes_lets_the_set_finish(tmp_path: Path, sig: int) -> None:
    r = _start(tmp_path, "--duration", "3", "--quiet")
    r.wait_until(lambda: _writing(tmp_path / "o"), timeout=180)
    r.signal(sig)
    _, err = _end(r, CODE[sig])
    summary = check_outputs(tmp_path / "o")
    assert summary is not None and summary["status"] == "ok"
    assert "replay.html" in set(summary["files"])
    assert "finishing the output files" in err


@pytest.mark.parametrize("sig", [INT, TERM], ids=["SIGINT", "SIGTERM"])
def test_second_signal_during_the_writes_aborts_them_cleanly(tmp_path: Path, sig: int) -> None:
    r = _start(tmp_path, "--duration", "3", "--quiet")
    r.wait_until(lambda: _writing(tmp_path / "o"), timeout=180)
    r.signal(sig, times=2, gap=0.2)
    _, err = _end(r, CODE[sig])
    assert check_outputs(tmp_path / "o") is None
    assert "while its outputs were written (the unfinished set was removed)" in err


def test_signal_in_the_simulation_then_in_the_writes(tmp_path: Path) -> None:
    r = _start(tmp_path, "--duration", "40")
    r.wait_until(lambda: _progress(r) > 10.0)
    r.signal(INT)
    r.wait_until(lambda: _writing(tmp_path / "o"))
    r.signal(INT)
    _end(r, 130)
    assert check_outputs(tmp_path / "o") is None


def test_two_quick_signals_during_the_simulation(tmp_path: Path) -> None:
    r = _start(tmp_path, "--duration", "40")
    r.wait_until(lambda: _progress(r) > 10.0)
    r.signal(INT, times=2, gap=0.01)
    _end(r, 130)
    check_outputs(tmp_path / "o")  # nothing or a complete set, never a partial one


def test_the_first_signal_sets_the_exit_code(tmp_path: Path) -> None:
    r = _start(tmp_path, "--duration", "40")
    r.wait_until(lambda: _progress(r) > 10.0)
    r.signal(TERM)
    time.sleep(0.01)
    r.signal(INT)
    _end(r, 143)
    check_outputs(tmp_path / "o")


def test_interrupted_load_keeps_the_previous_set(tmp_path: Path) -> None:
    proc = run(
        "run", str(write_case1(tmp_path)), "--out", "o", "--duration", "0.3", "--quiet",
        cwd=tmp_path,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    before = check_outputs(tmp_path / "o")
    r = _start(tmp_path, "--duration", "60")
    r.wait_until(lambda: _handlers_installed(r))
    r.signal(INT)
    _end(r, 130)
    after = check_outputs(tmp_path / "o")
    assert before is not None and after is not None and after["manifest"] == before["manifest"]


def test_aborted_writes_leave_no_mixed_set(tmp_path: Path) -> None:
    proc = run(
        "run", str(write_case1(tmp_path)), "--out", "o", "--duration", "0.3", "--quiet",
        cwd=tmp_path,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    r = _start(tmp_path, "--duration", "3", "--quiet")
    r.wait_until(lambda: _writing(tmp_path / "o") and not (tmp_path / "o/summary.json").exists())
    r.signal(INT, times=2, gap=0.2)
    _end(r, 130)
    assert check_outputs(tmp_path / "o") is None


# ---- the handler's rules (in process) -------------------------------------------------------


def test_handler_phases() -> None:
    from vffnull.app.interrupts import Interrupts

    loading = Interrupts()
    with pytest.raises(KeyboardInterrupt):
        loading._handle(TERM, None)
    assert loading.exit_code() == 143 and loading.signal_name == "SIGTERM"

    ticks = Interrupts()
    with ticks.at_ticks():
        ticks._handle(INT, None)  # the first one waits for the end of the tick
        with pytest.raises(KeyboardInterrupt):
            ticks.check()
        ticks.check()  # raised once only
        with pytest.raises(KeyboardInterrupt):
            ticks._handle(INT, None)  # a second one at once
    assert ticks.exit_code() == 130

    writing = Interrupts()
    with writing.deferred():
        writing._handle(INT, None)  # finish the files
        with pytest.raises(KeyboardInterrupt):
            writing._handle(TERM, None)  # abort them
        writing._handle(INT, None)  # the clean-up is not interrupted
    assert writing.exit_code() == 130 and len(writing.received) == 3


def test_a_signal_swallowed_while_loading_stops_the_simulation_before_its_first_tick() -> None:
    """A signal during loading whose exception a library swallowed (raised inside an import, it
    can come out as a RuntimeError that the library catches) stops the command when the
    simulation starts, instead of being forgotten."""
    from vffnull.app.interrupts import Interrupts

    loading = Interrupts()
    with contextlib.suppress(KeyboardInterrupt):  # raised, and swallowed
        loading._handle(INT, None)
    ticks_started = False
    with pytest.raises(KeyboardInterrupt), loading.at_ticks():
        ticks_started = True
    assert not ticks_started and loading.exit_code() == 130


def test_an_exception_after_a_signal_is_reported_as_the_interrupt(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """A RuntimeError that a signal caused without chaining to it (numba's compiler called
    back during a Ctrl-C) ends the command as interrupted: exit 130, one line, no traceback."""
    import vffnull.app.cli as cli
    from vffnull.app.interrupts import Interrupts

    def interrupted_compile(args, interrupts: Interrupts) -> int:
        interrupts.received.append(INT)
        raise RuntimeError("no compiled object yet for <Library 'paper_step'>")

    monkeypatch.setattr(cli, "_cmd_run", interrupted_compile)
    assert cli.main(["run", "paper_case1"]) == 130
    err = capsys.readouterr().err
    assert "vffnull: interrupted (SIGINT)" in err and "Traceback" not in err


def test_caused_by_interrupt_follows_the_chain() -> None:
    from vffnull.app.interrupts import caused_by_interrupt

    try:
        try:
            raise KeyboardInterrupt
        except KeyboardInterrupt as exc:
            raise SystemError("returned a result with an exception set") from exc
    except SystemError as err:
        assert caused_by_interrupt(err)
    assert not caused_by_interrupt(SystemError("other"))


def test_the_raised_interrupt_keeps_the_exit_code_of_python_m(tmp_path: Path) -> None:
    """A KeyboardInterrupt that ends a string ``exec`` makes ``python -m`` die by SIGINT at exit
    even when it was caught; the handler's exception does not, and the command's code stays."""
    import subprocess
    import sys

    (tmp_path / "probe.py").write_text(
        "import sys\n"
        "from vffnull.app.interrupts import Interrupted, Interrupts\n"
        "kind = sys.argv[1]\n"
        "handler = Interrupts()\n"
        "def raise_it():\n"
        "    if kind == 'handler':\n"
        "        handler._handle(15, None)\n"
        "    raise KeyboardInterrupt\n"
        "try:\n"
        "    exec('raise_it()', {'raise_it': raise_it})\n"
        "except KeyboardInterrupt as exc:\n"
        "    print(type(exc).__name__)\n"
        "sys.exit(handler.exit_code() or 7)\n"
    )

    def code(kind: str) -> tuple[int, str]:
        proc = subprocess.run(
            [sys.executable, "-m", "probe", kind], cwd=tmp_path, capture_output=True, text=True
        )
        return proc.returncode, proc.stdout.strip()

    assert code("plain") == (-INT, "KeyboardInterrupt")  # CPython's behaviour, the cause
    assert code("handler") == (143, "Interrupted")  # the handler's: the command's code kept


def test_a_signal_after_the_command_is_done_changes_nothing(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """Once the command has returned, a signal neither raises nor changes the exit code; the
    process's entry point keeps the handlers until it exits (a signal's default action would
    kill it with 130 or 143 after a complete run, or, SIGINT, be swallowed at shutdown)."""
    import vffnull.app.cli as cli
    from vffnull.app.interrupts import Interrupts

    done = Interrupts()
    done.finish()
    done._handle(TERM, None)  # ignored: no exception, nothing recorded
    assert done.received == [] and done.exit_code() is None
    seen: list[Interrupts] = []

    def quick(args, interrupts: Interrupts) -> int:
        seen.append(interrupts)
        return 0

    monkeypatch.setattr(cli, "_cmd_run", quick)
    before, before_int = signal.getsignal(signal.SIGTERM), signal.getsignal(signal.SIGINT)
    try:
        assert cli.main(["run", "paper_case1"], keep_handlers=True) == 0
        kept = signal.getsignal(signal.SIGTERM)
        assert kept is not before
        signal.raise_signal(signal.SIGTERM)  # the process's own handler: ignored
        assert seen[0].received == []
    finally:
        signal.signal(signal.SIGTERM, before)
        signal.signal(signal.SIGINT, before_int)
    assert cli.main(["run", "paper_case1"]) == 0
    assert signal.getsignal(signal.SIGTERM) is before  # (a library call puts them back)


def test_a_signal_swallowed_while_the_command_loaded_stops_it_before_it_starts(
    capsys: pytest.CaptureFixture[str],
) -> None:
    """The entry point's handlers recorded a SIGINT whose exception an import swallowed: the
    command does not start (``vffnull bench`` would run for 20 s), exit 130, one line."""
    from vffnull.app.cli import main
    from vffnull.app.interrupts import Interrupts

    interrupts = Interrupts()
    interrupts.received.append(INT)
    assert main(["scenarios"], interrupts=interrupts) == CODE[INT]
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err.strip() == "vffnull: interrupted (SIGINT)"
