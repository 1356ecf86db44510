#!/usr/bin/env python3
"""Screenshot a replay page with headless Chromium (for the README's picture).

Usage::

    .venv/bin/python scripts/screenshot_replay.py [REPLAY_HTML] [OUT_PNG] [--t SECONDS]

Without ``REPLAY_HTML``, the paper's case 1 (``scenarios/paper_case1.toml``) is simulated into
a temporary folder first (``vffnull run ... --no-plots``) and its replay is used. ``OUT_PNG``
defaults to ``docs/replay_planar.png``. The page is seeked to ``--t`` (simulation time [s])
through its ``#t=`` fragment, so the picture is the same every time.

``--compare REF_PNG`` then prints how much the picture differs from ``REF_PNG`` (the share of
pixels that differ at all and by more than 16 levels in a channel, and the largest difference),
e.g. to check that a change to the viewer leaves ``docs/replay_planar.png`` as it was.
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def chromium() -> str:
    """The Chromium binary (exits with a message if there is none)."""
    for name in ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable"):
        found = shutil.which(name)
        if found:
            return found
    sys.exit("screenshot_replay: chromium not found (run scripts/ensure_chromium.sh)")


def simulate(scenario: Path, out_dir: Path) -> Path:
    """Run a scenario with vffnull's command line; returns its replay.html."""
    code = "import sys; from vffnull.app.cli import main; sys.exit(main(sys.argv[1:]))"
    cmd = [sys.executable, "-c", code, "run", str(scenario), "--out", str(out_dir)]
    subprocess.run([*cmd, "--no-plots", "--quiet"], check=True)
    replay = out_dir / "replay.html"
    if not replay.exists():
        sys.exit(f"screenshot_replay: {scenario} wrote no replay.html")
    return replay


def screenshot(page: Path, png: Path, *, t: float, size: tuple[int, int], budget_ms: int) -> None:
    """Headless Chromium screenshot of ``page`` seeked to ``t`` [s]."""
    png.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="vffchrome-") as profile:
        cmd = [
            chromium(),
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--use-angle=swiftshader",
            "--enable-unsafe-swiftshader",
            "--disable-dev-shm-usage",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--disable-quic",
            "--no-first-run",
            "--hide-scrollbars",
            f"--user-data-dir={profile}",
            f"--window-size={size[0]},{size[1]}",
            f"--virtual-time-budget={budget_ms}",
            f"--screenshot={png}",
            f"{page.resolve().as_uri()}#t={t:g}",
        ]
        proc = subprocess.run(cmd, capture_output=True, timeout=180, check=False)
    if not png.exists():
        sys.exit(f"screenshot_replay: no screenshot:\n{proc.stderr.decode(errors='replace')}")


def compare(png: Path, ref: Path) -> str:
    """How much ``png`` differs from ``ref``, as one line."""
    import numpy as np
    from PIL import Image

    a = np.asarray(Image.open(png).convert("RGB"), dtype=int)
    b = np.asarray(Image.open(ref).convert("RGB"), dtype=int)
    if a.shape != b.shape:
        return f"{png} is {a.shape[1]}x{a.shape[0]} px, {ref} is {b.shape[1]}x{b.shape[0]} px"
    d = np.abs(a - b).max(axis=2)
    return (
        f"{png} vs {ref}: {100 * np.mean(d > 0):.3f} % of the pixels differ, "
        f"{100 * np.mean(d > 16):.3f} % by more than 16 levels, at most {int(d.max())}"
    )


def main(argv: list[str] | None = None) -> int:
    """Command line entry point."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("replay", nargs="?", type=Path, help="replay.html (default: simulate)")
    parser.add_argument("out", nargs="?", type=Path, default=ROOT / "docs" / "replay_planar.png")
    parser.add_argument("--t", type=float, default=8.0, help="simulation time to show [s]")
    parser.add_argument("--scenario", type=Path, default=ROOT / "scenarios" / "paper_case1.toml")
    parser.add_argument("--size", default="1024x640", help="window WIDTHxHEIGHT [px]")
    parser.add_argument("--budget-ms", type=int, default=4000, help="virtual time [ms]")
    parser.add_argument("--compare", type=Path, metavar="REF_PNG", help="print the difference")
    args = parser.parse_args(argv)
    width, height = (int(v) for v in args.size.lower().split("x"))
    if args.compare is not None and not args.compare.is_file():
        sys.exit(f"screenshot_replay: no such picture: {args.compare}")
    with tempfile.TemporaryDirectory(prefix="vffreplay-") as tmp:
        page = args.replay or simulate(args.scenario, Path(tmp) / "run")
        screenshot(page, args.out, t=args.t, size=(width, height), budget_ms=args.budget_ms)
    print(args.out)
    if args.compare is not None:
        print(compare(args.out, args.compare))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
