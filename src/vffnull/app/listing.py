"""``vffnull scenarios``: the text that lists the shipped scenarios, sweeps and robots."""

from __future__ import annotations

from vffnull.app.terminal import printable
from vffnull.resources import Shipped, ShippedFile

__all__ = ["format_shipped"]


def _rows(files: tuple[ShippedFile, ...], width: int) -> list[str]:
    return [f"  {printable(f.name):<{width}}  {printable(f.description)}".rstrip() for f in files]


def format_shipped(shipped: Shipped) -> str:
    """The shipped files by kind, one per line with its description, and where they are.

    Args:
        shipped: What :func:`vffnull.resources.compute_shipped` found.
    """
    every = shipped.scenarios + shipped.sweeps + shipped.robots
    width = max((len(f.name) for f in every), default=0)
    lines = ["scenarios (vffnull run NAME):", *_rows(shipped.scenarios, width)]
    if shipped.sweeps:
        lines += ["sweeps (vffnull sweep NAME):", *_rows(shipped.sweeps, width)]
    lines += [
        'robots (vffnull inspect NAME; robot.example_robot = "NAME" in a scenario):',
        *_rows(shipped.robots, width),
        "",
        "the files are in:",
    ]
    folders = sorted({str(f.path.parent) for f in every})
    lines += [f"  {printable(folder)}" for folder in folders]
    lines.append("more robots, from example-robot-data: vffnull inspect --list")
    return "\n".join(lines)
