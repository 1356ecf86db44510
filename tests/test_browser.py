"""The 3-D view as a person sees it: headless Chromium screenshots of replays and the live page.

Chromium must be installed (``scripts/ensure_chromium.sh`` does it): without it these tests
skip, except under ``CI=true`` where they fail. Pages are opened from ``file://`` or from the
live server on 127.0.0.1; nothing else is reached.

Replays are seeked deterministically with the page's ``#t=<seconds>`` fragment, and the
pixel checks look where the camera the page reports projects the robot and the obstacles.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import numpy as np
import psutil
import pytest
from browser import (
    PLANAR_COLOR,
    color_mask,
    dump_dom,
    load_png,
    meshcat_servers_of,
    panda_replay_data,
    planar_models,
    planar_replay_data,
    project_info,
    replay_info,
    require_chromium,
    screenshot,
    window_fraction,
)

from vffnull.viz.replay import save_replay
from vffnull.viz.viewer import LiveViewer, ObstacleShape, OverlayFrame, ReplayData, ViewerStyle

RED = (220, 20, 20)
ORANGE = tuple(round(255 * c) for c in PLANAR_COLOR[:3])
BLUE = (25, 75, 230)


@pytest.fixture(scope="module")
def chromium_exe() -> str:
    return require_chromium()


def _status(url: str) -> str:
    dom = dump_dom(url, budget_ms=3000)
    m = re.search(r'data-vff-status="([^"]*)"', dom)
    return m.group(1) if m else "no status"


def _link_points(data: ReplayData, k: int) -> list[np.ndarray]:
    """World midpoints of the planar arm's links at sample ``k``."""
    import pinocchio as pin

    d = data.model.createData()
    pin.forwardKinematics(data.model, d, data.q[k])
    return [d.oMi[j].act(np.array([0.5, 0.0, 0.0])) for j in range(1, data.model.njoints)]


def _sample_at(data: ReplayData, time: float) -> int:
    return int(np.searchsorted(data.t, time + 1e-9, side="right") - 1)


def test_planar_replay_screenshots(chromium_exe: str, tmp_path: Path) -> None:
    data = planar_replay_data(tmp_path, seconds=3.0)
    page = save_replay(tmp_path / "replay.html", data)
    info = replay_info(page)
    assert info["planar"]
    assert _status(page.as_uri() + "#t=0.5") == "ready"
    shots = {}
    for when in (0.5, 2.5):
        png = screenshot(f"{page.as_uri()}#t={when}", tmp_path / f"t{when}.png", budget_ms=3000)
        shots[when] = img = load_png(png)
        assert img.shape == (768, 1024, 3)
        assert img.reshape(-1, 3).std(axis=0).max() > 20, "the picture is uniform"
        k = _sample_at(data, when)
        red, orange = color_mask(img, RED), color_mask(img, ORANGE)
        # The disk (r = 0.25 m) where the camera puts it, and red nowhere far from it.
        c, r = project_info(info, data.obstacles[0].positions[k])
        assert window_fraction(red, c, r, 8) > 0.9, f"no red disk at ({c:.0f}, {r:.0f}), t={when}"
        rows, cols = np.nonzero(red)
        assert np.hypot(cols.mean() - c, rows.mean() - r) < 15
        # Every link the disk does not cover, orange, where it is.
        for p in _link_points(data, k):
            if np.linalg.norm(p - data.obstacles[0].positions[k]) < 0.35:
                continue
            c, r = project_info(info, p)
            assert window_fraction(orange, c, r, 3) > 0.5, f"no link at ({c:.0f}, {r:.0f})"
        assert orange.sum() > 2000
    # The animation moved: the frames differ, the disk went down the screen.
    diff = np.abs(shots[0.5].astype(int) - shots[2.5].astype(int)).max(axis=2) > 30
    assert diff.mean() > 0.01
    rows0 = np.nonzero(color_mask(shots[0.5], RED))[0].mean()
    rows1 = np.nonzero(color_mask(shots[2.5], RED))[0].mean()
    assert rows1 > rows0 + 50
    # Field overlays: at 2.5 s the disk is among the links; arrows (magenta) are drawn.
    k = _sample_at(data, 2.5)
    assert data.overlays is not None and data.overlays.active[k].any()
    assert color_mask(shots[2.5], (242, 0, 191)).sum() > 30


def test_replay_plays_by_itself(chromium_exe: str, tmp_path: Path) -> None:
    data = planar_replay_data(tmp_path, seconds=3.0)
    page = save_replay(tmp_path / "replay.html", data)
    a = load_png(screenshot(page.as_uri(), tmp_path / "a.png", budget_ms=1500))
    b = load_png(screenshot(page.as_uri(), tmp_path / "b.png", budget_ms=3500))
    diff = np.abs(a.astype(int) - b.astype(int)).max(axis=2) > 30
    assert diff.mean() > 0.005, "autoplay did not move anything"


def test_panda_replay_screenshot(chromium_exe: str, tmp_path: Path) -> None:
    data = panda_replay_data(seconds=2.0)
    style = ViewerStyle(robot_color=(0.1, 0.3, 0.9, 1.0))
    page = save_replay(tmp_path / "panda.html", data, style=style)
    info = replay_info(page)
    assert not info["planar"]
    shots = {}
    for when in (0.2, 1.8):
        img = shots[when] = load_png(
            screenshot(f"{page.as_uri()}#t={when}", tmp_path / f"p{when}.png", budget_ms=6000)
        )
        k = _sample_at(data, when)
        blue, red = color_mask(img, BLUE), color_mask(img, RED)
        assert blue.sum() > 3000, "no robot"
        import pinocchio as pin

        d = data.model.createData()
        pin.forwardKinematics(data.model, d, data.q[k])
        # The base and the elbow are blue where the camera puts them.
        for j in (1, 4):
            c, r = project_info(info, d.oMi[j].translation)
            assert window_fraction(blue, c, r, 12) > 0.2, (
                f"no robot at joint {j} ({c:.0f}, {r:.0f})"
            )
        c, r = project_info(info, data.obstacles[0].positions[k])
        assert window_fraction(red, c, r, 5) > 0.9, f"no red ball at ({c:.0f}, {r:.0f})"
    diff = np.abs(shots[0.2].astype(int) - shots[1.8].astype(int)).max(axis=2) > 30
    assert diff.mean() > 0.01


def test_panda_replay_with_mesh_materials_loads(chromium_exe: str, tmp_path: Path) -> None:
    page = save_replay(tmp_path / "panda.html", panda_replay_data(seconds=1.0))
    assert _status(page.as_uri() + "#t=0.5") == "ready"
    img = load_png(screenshot(page.as_uri() + "#t=0.5", tmp_path / "p.png", budget_ms=6000))
    # White and dark grey Collada materials: plenty of near-white and dark pixels.
    bright = (img.min(axis=2) > 200) & (np.ptp(img, axis=2) < 12)
    dark = img.max(axis=2) < 80
    assert bright.sum() > 1000 and dark.sum() > 200


def test_replay_works_without_network(chromium_exe: str, tmp_path: Path) -> None:
    data = planar_replay_data(tmp_path, seconds=1.0)
    page = save_replay(tmp_path / "replay.html", data)
    text = page.read_text(encoding="utf-8")
    assert not re.search(r"<script[^>]*\bsrc\s*=", text, re.I), "a script is not inline"
    assert not re.search(r"""\b(src|href)\s*=\s*["']?(https?:)?//""", text, re.I)
    # Every request but file:// goes to a dead proxy: the page must still come up.
    dom = dump_dom(
        page.as_uri() + "#t=0.5",
        budget_ms=3000,
        extra_args=["--proxy-server=http://127.0.0.1:9", "--proxy-bypass-list=<-loopback>"],
    )
    assert 'data-vff-status="ready"' in dom
    assert "t = 0.50 s" in dom
    # a time that is not a number seeks to the start (it showed "t = NaN s")
    dom = dump_dom(page.as_uri() + "#t=abc", budget_ms=3000)
    assert "t = 0.00 s / 1.00 s (paused)" in dom and "t = NaN" not in dom


def test_live_viewer_page(chromium_exe: str, tmp_path: Path) -> None:
    model, visual = planar_models(tmp_path)
    with LiveViewer(quiet=True) as lv:
        lv.load(model, visual, [ObstacleShape("disk", "cylinder", 0.25, 0.1, None)])
        q = np.array([0.3, 0.2, -0.3, 0.1])
        frame = OverlayFrame(
            np.array([[1.5, 0.5, 0.0]]),
            np.array([[1.8, 1.0, 0.0]]),
            np.array([[-10.0, -20.0, 0.0]]),
            np.array([True]),
        )
        for k in range(10):
            lv.update(q * (1 + k / 10), [[2.0, 1.5, 0.0]], [3.5, 1.5, 0.0], frame)
        img = load_png(screenshot(lv.url, tmp_path / "live.png", budget_ms=4000))
        pid = lv.process.pid if lv.process else -1
        assert color_mask(img, ORANGE).sum() > 1500, "no robot on the live page"
        assert color_mask(img, RED).sum() > 500, "no obstacle on the live page"
        assert color_mask(img, (242, 0, 191)).sum() > 20, "no force arrow on the live page"
    assert not psutil.pid_exists(pid) or psutil.Process(pid).status() == psutil.STATUS_ZOMBIE
    leftovers = meshcat_servers_of(os.getpid())
    assert not leftovers, f"meshcat server processes left: {leftovers}"
