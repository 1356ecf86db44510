"""Headless Chromium helpers for the browser tests (screenshots and DOM dumps).

Chromium runs with a fresh profile, no sandbox (tests run as root in CI), software WebGL
(SwiftShader through ANGLE) and every background network feature off: the pages it opens are
``file://`` replays or the live viewer on 127.0.0.1.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np
import pytest

__all__ = [
    "BrowserError",
    "chromium",
    "color_mask",
    "dump_dom",
    "load_png",
    "require_chromium",
    "screenshot",
]

WINDOW = (1024, 768)


class BrowserError(RuntimeError):
    """Chromium failed or timed out."""


def chromium() -> str | None:
    """Path of the Chromium binary, or None."""
    for name in ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable"):
        found = shutil.which(name)
        if found:
            return found
    return None


def require_chromium() -> str:
    """The Chromium binary; skips the test if missing, or fails it when ``CI=true``."""
    exe = chromium()
    if exe is None:
        msg = (
            "chromium is not installed "
            "(run scripts/ensure_chromium.sh, or apt-get install chromium)"
        )
        if os.environ.get("CI") == "true":
            pytest.fail(f"CI=true but {msg}")
        pytest.skip(msg)
    return exe


def _base_args(exe: str, profile: str, budget_ms: int, size: tuple[int, int]) -> list[str]:
    return [
        exe,
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--use-angle=swiftshader",
        "--enable-unsafe-swiftshader",
        "--disable-dev-shm-usage",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-default-apps",
        "--disable-extensions",
        "--disable-sync",
        "--disable-quic",
        "--disable-breakpad",
        "--no-first-run",
        "--no-default-browser-check",
        "--hide-scrollbars",
        "--mute-audio",
        f"--user-data-dir={profile}",
        f"--window-size={size[0]},{size[1]}",
        f"--virtual-time-budget={int(budget_ms)}",
    ]


def _run(args: list[str], timeout: float) -> subprocess.CompletedProcess[bytes]:
    try:
        return subprocess.run(
            args,
            stdin=subprocess.DEVNULL,
            capture_output=True,
            timeout=timeout,
            check=False,
            start_new_session=True,
        )
    except subprocess.TimeoutExpired as exc:
        raise BrowserError(f"chromium timed out after {timeout} s") from exc


def screenshot(
    url: str,
    png: str | os.PathLike[str] | None = None,
    *,
    budget_ms: int = 5000,
    timeout: float = 120.0,
    size: tuple[int, int] = WINDOW,
) -> Path:
    """Screenshot a page with headless Chromium.

    Args:
        url: Page to open (``file://...`` or ``http://127.0.0.1:...``).
        png: Output file; None writes into a temporary folder.
        budget_ms: Virtual time the page gets before the shot [ms].
        timeout: Wall-clock limit for Chromium [s].
        size: Window width and height [px].

    Returns:
        The PNG file.
    """
    exe = require_chromium()
    out = Path(png) if png is not None else Path(tempfile.mkdtemp(prefix="vffshot-")) / "shot.png"
    out.parent.mkdir(parents=True, exist_ok=True)
    if out.exists():
        out.unlink()
    with tempfile.TemporaryDirectory(prefix="vffchrome-") as profile:
        args = [*_base_args(exe, profile, budget_ms, size), f"--screenshot={out}", url]
        proc = _run(args, timeout)
    if not out.exists() or out.stat().st_size == 0:
        err = proc.stderr.decode("utf-8", "replace")[-3000:]
        raise BrowserError(f"no screenshot (exit {proc.returncode}):\n{err}")
    return out


def dump_dom(url: str, *, budget_ms: int = 5000, timeout: float = 120.0) -> str:
    """The page's DOM (serialized HTML) after ``budget_ms`` of virtual time."""
    exe = require_chromium()
    with tempfile.TemporaryDirectory(prefix="vffchrome-") as profile:
        args = [*_base_args(exe, profile, budget_ms, WINDOW), "--dump-dom", url]
        proc = _run(args, timeout)
    if proc.returncode != 0 and not proc.stdout:
        err = proc.stderr.decode("utf-8", "replace")[-3000:]
        raise BrowserError(f"chromium --dump-dom failed (exit {proc.returncode}):\n{err}")
    return proc.stdout.decode("utf-8", "replace")


def load_png(path: str | os.PathLike[str]) -> np.ndarray:
    """An RGB image as a (H, W, 3) uint8 array."""
    from PIL import Image

    with Image.open(path) as im:
        return np.asarray(im.convert("RGB"), dtype=np.uint8)


def color_mask(img: np.ndarray, rgb: tuple[int, int, int], *, tol: float = 0.28) -> np.ndarray:
    """Pixels whose colour is close in *hue and saturation* to ``rgb`` (shading-tolerant).

    Compares chromaticity (the colour divided by its brightness) so that lit and shaded
    parts of a uniformly coloured object both match.

    Args:
        img: Image, (H, W, 3) uint8.
        rgb: Target colour, 0-255.
        tol: Largest distance between chromaticity vectors (unit-sum RGB) [-].

    Returns:
        Boolean mask (H, W).
    """
    x = img.astype(float) + 1.0
    c = x / x.sum(axis=2, keepdims=True)
    t = np.asarray(rgb, dtype=float) + 1.0
    tc = t / t.sum()
    close = np.linalg.norm(c - tc, axis=2) < tol * np.linalg.norm(tc - 1.0 / 3.0)
    # Ignore dark pixels (chromaticity is noisy there) and near-greys for saturated targets.
    bright = x.max(axis=2) > 40
    return close & bright
