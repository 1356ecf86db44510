"""The 3-D views that `vffnull run` itself produces, seen in headless Chromium.

- the replay.html of a short paper case 1 run: robot and disk visible, a later frame differs;
- the live page during `vffnull run --live`: robot and disk visible while the run goes on, and
  no meshcat server process outlives the command.

Without Chromium these tests skip, except under ``CI=true`` where they fail (see browser.py).
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from browser import color_mask, load_png, meshcat_servers_of, require_chromium, screenshot

ROOT = Path(__file__).resolve().parents[1]
CASE1 = ROOT / "scenarios" / "paper_case1.toml"
RED = (220, 20, 20)


@pytest.fixture(scope="module")
def chromium_exe() -> str:
    return require_chromium()


def _not_blank(img: np.ndarray) -> None:
    assert float(img.std()) > 5.0, "the page is blank"


def test_replay_of_a_real_run(chromium_exe: str, tmp_path: Path) -> None:
    out = tmp_path / "case1"
    proc = subprocess.run(
        [sys.executable, "-m", "vffnull.app.cli", "run", str(CASE1), "--out", str(out),
         "--duration", "3", "--no-plots", "--quiet"],
        capture_output=True, text=True, timeout=600, check=False,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    page = out / "replay.html"
    assert page.is_file()
    first = load_png(screenshot(f"{page.as_uri()}#t=0.2", tmp_path / "a.png"))
    later = load_png(screenshot(f"{page.as_uri()}#t=2.5", tmp_path / "b.png"))
    _not_blank(first)
    assert color_mask(first, RED).sum() > 300, "no disk in the replay"
    robot = np.abs(first.astype(float) - first[5, -5].astype(float)).sum(axis=2) > 60
    assert robot.sum() > 2000, "nothing but background in the replay"
    assert np.abs(first.astype(float) - later.astype(float)).mean() > 0.5, (
        "the replay does not move"
    )


def test_live_page_during_a_run(chromium_exe: str, tmp_path: Path) -> None:
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    proc = subprocess.Popen(
        [sys.executable, "-m", "vffnull.app.cli", "run", str(CASE1), "--live", "--duration", "10",
         "--out", str(tmp_path / "live"), "--no-plots", "--no-replay", "--quiet"],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env,
    )  # fmt: skip
    try:
        assert proc.stdout is not None
        url = None
        start = time.monotonic()
        while url is None and time.monotonic() - start < 60:
            line = proc.stdout.readline()
            if not line:
                break
            match = re.search(r"(http://127\.0\.0\.1:\d+/\S*)", line)
            url = match.group(1) if match else None
        assert url is not None, "the live run printed no viewer URL"
        img = load_png(screenshot(url, tmp_path / "live.png", wall_ms=4000))
        _not_blank(img)
        assert color_mask(img, RED).sum() > 300, "no disk on the live page"
        assert proc.poll() is None, "the run ended before the screenshot: not a live view"
        assert meshcat_servers_of(proc.pid), "no meshcat server during the live run"
        proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 0
    deadline = time.monotonic() + 5
    while meshcat_servers_of(proc.pid) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not meshcat_servers_of(proc.pid), "a meshcat server outlived `vffnull run --live`"
