"""`vffnull run --live` stops its meshcat server however the command ends (Ctrl-C included)."""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

from browser import meshcat_servers_of

CASE1 = Path(__file__).resolve().parents[1] / "scenarios" / "paper_case1.toml"


def test_ctrl_c_stops_the_run_and_its_server(tmp_path: Path) -> None:
    proc = subprocess.Popen(
        [sys.executable, "-m", "vffnull.app.cli", "run", str(CASE1), "--live", "--duration", "30",
         "--out", str(tmp_path / "live"), "--no-plots", "--no-replay", "--quiet"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        env=dict(os.environ, PYTHONUNBUFFERED="1"),
    )  # fmt: skip
    try:
        assert proc.stdout is not None
        line = proc.stdout.readline()
        assert re.search(r"http://127\.0\.0\.1:\d+/", line), line
        time.sleep(1.0)
        assert meshcat_servers_of(proc.pid), "no live server is running during the run"
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 130, err
    assert "interrupted" in err and "Traceback" not in err
    deadline = time.monotonic() + 5
    while meshcat_servers_of(proc.pid) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not meshcat_servers_of(proc.pid), "the meshcat server outlived the interrupted command"
