"""Sweeps on Ray: a local Ray instance gives the local pool's rows to the last bit; without Ray,
``--ray`` says how to install it in one line.

The Ray test is skipped, with its reason shown, where Ray is not installed (``make test``
installs it: the ``ray`` extra); under ``CI=true`` a missing Ray fails it.
"""

from __future__ import annotations

import importlib.util
import os
import sys
from pathlib import Path

import pytest

from vffnull.app.cli import main
from vffnull.app.sweep import INSTALL_HINT, run_sweep

TIMING = {"wall_time_s", "assembly_wall_s", "first_tick_wall_s", "real_time_factor"}
SWEEP = """
scenario = "paper_case1"
duration = 0.2
[grid]
"field.gamma" = [0.02, 0.08]
[random]
samples = 1
seed = 4
"field.eta0" = { uniform = [0.6, 1.0] }
"""
HAVE_RAY = importlib.util.find_spec("ray") is not None


def _rows(outcome: object) -> list[dict]:
    rows = []
    for row in outcome.rows:  # type: ignore[attr-defined]
        summary = {k: v for k, v in row["summary"].items() if k not in TIMING}
        rows.append(row | {"summary": summary})
    return rows


def test_ray_local_instance_gives_the_pool_rows(tmp_path: Path) -> None:
    if not HAVE_RAY:
        if os.environ.get("CI") == "true":
            pytest.fail("Ray is not installed (make test installs the ray extra)")
        pytest.skip("Ray is not installed: pip install -e '.[dev,ray]' (make install) runs this")
    sweep = tmp_path / "sweep.toml"
    sweep.write_text(SWEEP)
    pool = run_sweep(sweep, tmp_path / "pool", workers=2, stream=None)
    ray = run_sweep(sweep, tmp_path / "ray", workers=2, ray=True, stream=None)
    assert pool.code == ray.code == 0
    assert _rows(ray) == _rows(pool)
    for row in ray.rows:
        assert (tmp_path / "ray" / "runs" / row["run"] / "timeseries.npz").is_file()
    assert (tmp_path / "ray" / "sweep.csv").is_file()
    import ray as ray_module

    assert not ray_module.is_initialized()  # the local instance was stopped


def test_ray_missing_says_how_to_install_it(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setitem(sys.modules, "ray", None)  # `import ray` raises ImportError
    sweep = tmp_path / "sweep.toml"
    sweep.write_text(SWEEP)
    assert main(["sweep", str(sweep), "--ray", "--out", str(tmp_path / "out")]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert lines == [f"vffnull: error: {INSTALL_HINT}"]
    assert "pip install 'vffnull[ray]'" in lines[0]
    assert not (tmp_path / "out").exists()


def test_ray_option_before_the_file(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    # `vffnull sweep --ray SWEEP.toml`: the file is not taken for a cluster address
    monkeypatch.setitem(sys.modules, "ray", None)
    sweep = tmp_path / "sweep.toml"
    sweep.write_text(SWEEP)
    assert main(["sweep", "--ray", str(sweep)]) == 2
    assert INSTALL_HINT in capsys.readouterr().err


def _need_ray() -> None:
    if not HAVE_RAY:
        if os.environ.get("CI") == "true":
            pytest.fail("Ray is not installed (make test installs the ray extra)")
        pytest.skip("Ray is not installed: pip install -e '.[dev,ray]' (make install) runs this")


def test_a_cluster_that_does_not_answer_is_one_line_and_writes_nothing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Ray itself retries for minutes; nothing listening at HOST:PORT is refused at once, and
    a failed connection leaves no output folder (a later sweep there is not refused)."""
    import socket

    _need_ray()
    with socket.socket() as sock:  # a port nothing listens on
        sock.bind(("127.0.0.1", 0))
        port = sock.getsockname()[1]
    sweep = tmp_path / "sweep.toml"
    sweep.write_text(SWEEP)
    for address in (f"127.0.0.1:{port}", "garbage"):
        assert main(["sweep", str(sweep), "--ray", address, "--out", str(tmp_path / "o")]) == 2
        lines = capsys.readouterr().err.strip().splitlines()
        assert len(lines) == 1 and f"--ray {address}: cannot connect" in lines[0], lines
        assert not (tmp_path / "o").exists()


def test_sigterm_stops_a_ray_sweep_as_it_stops_a_local_one(tmp_path: Path) -> None:
    """Ray's core aborts the process on SIGTERM (exit 134, a stack dump) unless the command's
    handler is put back after connecting: then exit 143 and the interrupted sweep's line."""
    import signal

    from fuzz import Running, assert_no_traceback

    _need_ray()
    sweep = tmp_path / "long.toml"
    sweep.write_text(
        'scenario = "paper_case1"\nduration = 10\n[grid]\n"field.gamma" = '
        "[0.02, 0.03, 0.04, 0.05, 0.06, 0.07, 0.08, 0.09, 0.1, 0.11, 0.12, 0.13]\n"
    )
    args = ("sweep", str(sweep), "--ray", "--workers", "2", "--out", "o")
    r = Running(*args, cwd=tmp_path, limit_memory=False)
    r.wait_until(lambda: "sweep: run 0000" in r.stderr or "0/12" in r.stderr, timeout=240)
    r.signal(signal.SIGTERM)
    code, out, err = r.finish()
    assert_no_traceback((out, err))
    assert code == 143, err[-2000:]
    assert "SIGTERM received" not in err and "*** " not in err  # (Ray's dump)
    assert "vffnull: sweep interrupted:" in err and (tmp_path / "o" / "sweep.csv").is_file()
