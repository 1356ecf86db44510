"""Headless Chromium helpers for the browser tests (screenshots and DOM dumps).

Chromium runs with a fresh profile, no sandbox (tests run as root in CI), software WebGL
(SwiftShader through ANGLE) and every background network feature off: the pages it opens are
``file://`` replays or the live viewer on 127.0.0.1.
"""

from __future__ import annotations

import contextlib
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
    "meshcat_servers_of",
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
        # a page that streams (the live viewer's websocket) never lets virtual time run out:
        # budget_ms <= 0 waits wall-clock time instead (see screenshot's wall_ms)
        *([f"--virtual-time-budget={int(budget_ms)}"] if budget_ms > 0 else []),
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
    extra_args: list[str] | None = None,
    wall_ms: int | None = None,
) -> Path:
    """Screenshot a page with headless Chromium.

    Args:
        url: Page to open (``file://...`` or ``http://127.0.0.1:...``).
        png: Output file; None writes into a temporary folder.
        budget_ms: Virtual time the page gets before the shot [ms].
        wall_ms: If given, wait this wall-clock time [ms] instead of a virtual-time budget
            (for pages that keep receiving data, such as the live viewer during a run).
        timeout: Wall-clock limit for Chromium [s].
        size: Window width and height [px].
        extra_args: More Chromium switches.

    Returns:
        The PNG file.
    """
    exe = require_chromium()
    out = Path(png) if png is not None else Path(tempfile.mkdtemp(prefix="vffshot-")) / "shot.png"
    out.parent.mkdir(parents=True, exist_ok=True)
    if out.exists():
        out.unlink()
    with tempfile.TemporaryDirectory(prefix="vffchrome-") as profile:
        budget = 0 if wall_ms is not None else budget_ms
        args = [*_base_args(exe, profile, budget, size), *(extra_args or [])]
        if wall_ms is not None:
            args.append(f"--timeout={int(wall_ms)}")
        args += [f"--screenshot={out}", url]
        proc = _run(args, timeout)
    if not out.exists() or out.stat().st_size == 0:
        err = proc.stderr.decode("utf-8", "replace")[-3000:]
        raise BrowserError(f"no screenshot (exit {proc.returncode}):\n{err}")
    return out


def dump_dom(
    url: str,
    *,
    budget_ms: int = 5000,
    timeout: float = 120.0,
    extra_args: list[str] | None = None,
) -> str:
    """The page's DOM (serialized HTML) after ``budget_ms`` of virtual time."""
    exe = require_chromium()
    with tempfile.TemporaryDirectory(prefix="vffchrome-") as profile:
        args = [
            *_base_args(exe, profile, budget_ms, WINDOW),
            *(extra_args or []),
            "--dump-dom",
            url,
        ]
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


# --------------------------------------------------------------------------------------------
# Test scenes (built here so that the viewer tests depend on nothing else of the package)
# --------------------------------------------------------------------------------------------

PLANAR_COLOR = (1.0, 0.55, 0.0, 1.0)  # orange links
PLANAR_URDF = """<?xml version="1.0"?>
<robot name="viewer_planar4">
  <material name="orange"><color rgba="1.0 0.55 0.0 1.0"/></material>
  <link name="base"/>
{links}
</robot>
"""
_LINK = """  <link name="link{i}">
    <visual>
      <origin xyz="0.5 0 0" rpy="0 1.5707963267949 0"/>
      <geometry><cylinder radius="0.05" length="1.0"/></geometry>
      <material name="orange"/>
    </visual>
    <inertial>
      <origin xyz="0.5 0 0"/><mass value="1"/>
      <inertia ixx="0.00125" iyy="0.084" izz="0.084" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="joint{i}" type="revolute">
    <parent link="{parent}"/><child link="link{i}"/>
    <origin xyz="{x} 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.1416" upper="3.1416" effort="100" velocity="5"/>
  </joint>"""


def write_planar_urdf(folder: str | os.PathLike[str]) -> Path:
    """The paper's planar arm: 4 revolute z joints, 1 m links along x, cylinders r = 0.05 m."""
    links = "\n".join(
        _LINK.format(i=i, parent="base" if i == 1 else f"link{i - 1}", x=0 if i == 1 else 1.0)
        for i in range(1, 5)
    )
    path = Path(folder) / "viewer_planar4.urdf"
    path.write_text(PLANAR_URDF.format(links=links), encoding="utf-8")
    return path


def planar_models(folder: str | os.PathLike[str]):  # -> (pin.Model, pin.GeometryModel)
    """Model and visual model of :func:`write_planar_urdf`'s arm."""
    import pinocchio as pin

    urdf = str(write_planar_urdf(folder))
    model = pin.buildModelFromUrdf(urdf)
    visual = pin.buildGeomFromUrdf(model, urdf, pin.GeometryType.VISUAL)
    return model, visual


def planar_replay_data(folder: str | os.PathLike[str], *, seconds: float = 3.0, rate: float = 100):
    """A planar arm sweeping while a disk (r = 0.25 m) slides down across its links.

    The overlays pair each link (a segment from joint to joint) with the disk; pairs within
    eta0 = 0.6 m are active and pushed away with a 1/distance law.
    """
    import pinocchio as pin

    from vffnull.viz.viewer import ObstacleTrack, Overlays, ReplayData

    model, visual = planar_models(folder)
    n = round(seconds * rate) + 1
    t = np.linspace(0.0, seconds, n)
    s = t / seconds
    q = np.stack([0.25 + 0.35 * s, 0.4 - 0.6 * s, -0.5 + 0.3 * s, 0.3 * np.sin(np.pi * s)], axis=1)
    disk = ObstacleTrack(
        "disk",
        "cylinder",
        0.25,
        0.1,
        None,
        np.stack([np.full(n, 2.3), 2.6 - 1.6 * s, np.zeros(n)], axis=1),
    )
    data = model.createData()
    ref = np.zeros((n, 3))
    p_pairs = model.nq
    wl = np.full((n, p_pairs, 3), np.nan)
    wo = np.full((n, p_pairs, 3), np.nan)
    force = np.zeros((n, p_pairs, 3))
    active = np.zeros((n, p_pairs), dtype=bool)
    for k in range(n):
        pin.forwardKinematics(model, data, q[k])
        ref[k] = data.oMi[model.nq].act(np.array([1.0, 0.0, 0.0]))
        c = disk.positions[k]
        for j in range(p_pairs):
            a = data.oMi[j + 1].translation
            b = data.oMi[j + 1].act(np.array([1.0, 0.0, 0.0]))
            u = np.clip(np.dot(c - a, b - a) / np.dot(b - a, b - a), 0.0, 1.0)
            p = a + u * (b - a)
            d = c - p
            eta = np.linalg.norm(d) - 0.25 - 0.05
            if eta < 0.6:
                nrm = d / np.linalg.norm(d)
                active[k, j] = True
                wl[k, j] = p + 0.05 * nrm
                wo[k, j] = c - 0.25 * nrm
                force[k, j] = -nrm * 10.0 * (1.0 / max(eta, 0.05) - 1.0 / 0.6)
    overlays = Overlays(wl, wo, force, active, tuple(f"link{j + 1}-disk" for j in range(p_pairs)))
    return ReplayData(model, visual, t, q, [disk], ref, overlays, title="viewer test: planar")


def panda_models():  # -> (pin.Model, pin.GeometryModel)
    """example-robot-data's Panda and its visual (Collada) model."""
    import importlib.metadata

    import pinocchio as pin

    dist = importlib.metadata.distribution("example-robot-data")
    rel = next(f for f in dist.files or () if str(f).endswith("panda_description/urdf/panda.urdf"))
    urdf = Path(str(dist.locate_file(rel))).resolve()
    share = next(p for p in urdf.parents if p.name == "example-robot-data").parent
    model = pin.buildModelFromUrdf(str(urdf))
    visual = pin.buildGeomFromUrdf(
        model, str(urdf), pin.GeometryType.VISUAL, package_dirs=[str(share)]
    )
    return model, visual


def panda_replay_data(*, seconds: float = 2.0, rate: float = 100):
    """The Panda swinging its first joint while a ball passes in front of it."""
    import pinocchio as pin

    from vffnull.viz.viewer import ObstacleTrack, Overlays, ReplayData

    model, visual = panda_models()
    n = round(seconds * rate) + 1
    t = np.linspace(0.0, seconds, n)
    s = t / seconds
    q0 = np.array([0.0, -0.4, 0.0, -2.0, 0.0, 1.6, 0.8, 0.02, 0.02])
    q = np.tile(q0, (n, 1))
    q[:, 0] = -0.6 + 1.2 * s
    q[:, 3] = -2.0 + 0.4 * np.sin(np.pi * s)
    ball = ObstacleTrack(
        "ball",
        "sphere",
        0.1,
        None,
        None,
        np.stack([np.full(n, 0.55), -0.5 + 1.0 * s, np.full(n, 0.45)], axis=1),
    )
    post = ObstacleTrack("post", "capsule", 0.05, 0.5, None, np.tile([0.1, -0.55, 0.35], (n, 1)))
    data = model.createData()
    ref = np.zeros((n, 3))
    links = (4, 6)  # pairs: joints 4 and 6 with the ball
    wl = np.full((n, len(links), 3), np.nan)
    wo = np.full((n, len(links), 3), np.nan)
    force = np.zeros((n, len(links), 3))
    active = np.zeros((n, len(links)), dtype=bool)
    for k in range(n):
        pin.forwardKinematics(model, data, q[k])
        ref[k] = data.oMi[7].translation
        c = ball.positions[k]
        for j, jid in enumerate(links):
            p = data.oMi[jid].translation
            d = c - p
            eta = np.linalg.norm(d) - 0.1 - 0.06
            if eta < 0.45:
                nrm = d / np.linalg.norm(d)
                active[k, j] = True
                wl[k, j] = p + 0.06 * nrm
                wo[k, j] = c - 0.1 * nrm
                force[k, j] = -nrm * 4.0 * (1.0 / max(eta, 0.05) - 1.0 / 0.45)
    return ReplayData(
        model, visual, t, q, [ball, post], ref, Overlays(wl, wo, force, active), title="Panda"
    )


def replay_info(html_path: str | os.PathLike[str]) -> dict:
    """The facts a replay page embeds about itself (camera, duration, colours...)."""
    import json
    import re

    text = Path(html_path).read_text(encoding="utf-8")
    m = re.search(r'<script type="application/json" id="vff-info">(.*?)</script>', text, re.S)
    assert m, "no vff-info block in the page"
    return json.loads(m.group(1).replace("<\\/", "</"))


def project(
    position, target, fov_deg: float, point, size: tuple[int, int] = WINDOW
) -> tuple[float, float]:
    """Pixel (column, row) where a camera looking from ``position`` at ``target`` (world z up,
    vertical field of view ``fov_deg``) puts a world point, in a ``size`` (width, height) view."""
    pos = np.asarray(position, dtype=float)
    f = np.asarray(target, dtype=float) - pos
    f /= np.linalg.norm(f)
    r = np.cross(f, [0.0, 0.0, 1.0])
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    p = np.asarray(point, dtype=float) - pos
    x, y, z = p @ r, p @ u, p @ f
    tan = np.tan(np.radians(fov_deg) / 2.0)
    w, h = size
    return (x / (z * tan * w / h) + 1.0) / 2.0 * w, (1.0 - y / (z * tan)) / 2.0 * h


def project_info(info: dict, point, size: tuple[int, int] = WINDOW) -> tuple[float, float]:
    """:func:`project` with the camera a replay page reports."""
    return project(info["camera_position"], info["camera_target"], info["camera_fov"], point, size)


def window_fraction(mask: np.ndarray, col: float, row: float, half: int) -> float:
    """Fraction of ``mask`` pixels in the square of half-size ``half`` around (col, row)."""
    r0, r1 = max(0, int(row) - half), min(mask.shape[0], int(row) + half + 1)
    c0, c1 = max(0, int(col) - half), min(mask.shape[1], int(col) + half + 1)
    win = mask[r0:r1, c0:c1]
    return float(win.mean()) if win.size else 0.0


def meshcat_servers_of(pid: int) -> list[int]:
    """Live (not zombie) meshcat server processes started by process ``pid``, even orphaned."""
    import psutil

    found = []
    for proc in psutil.process_iter(["pid", "cmdline"]):
        cmd = " ".join(proc.info["cmdline"] or ())
        if "_serve_main" in cmd and f"--parent-pid {pid}" in cmd:
            with contextlib.suppress(psutil.Error):
                if proc.status() != psutil.STATUS_ZOMBIE:
                    found.append(proc.info["pid"])
    return found
