"""Notebook-friendly API: show a run in a meshcat viewer, or save its replay page."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from vffnull.viz.viewer.commands import _WindowSink
from vffnull.viz.viewer.data import _as_replay_data
from vffnull.viz.viewer.live import LiveViewer
from vffnull.viz.viewer.replay_scene import _replay_scene
from vffnull.viz.viewer.style import ViewerStyle

__all__ = ["save_replay", "show"]


_SHARED_LIVE: list[LiveViewer] = []


def show(
    data: Any,
    viewer: Any = None,
    *,
    fps: float = 30.0,
    style: ViewerStyle | None = None,
    loop: bool = True,
) -> Any:
    """Show a run, animated, in a meshcat viewer (e.g. from a notebook).

    Args:
        data: A :class:`ReplayData`, or an object with a ``to_replay_data()`` method or a
            ``replay_data`` attribute (e.g. a simulation result).
        viewer: An existing ``meshcat.Visualizer`` (its path is used as the scene's root
            parent) or a :class:`LiveViewer`; None starts (once per process) a loopback-only
            :class:`LiveViewer`, closed when the interpreter exits.
        fps: Frame rate of the animation [1/s].
        style: Colours and sizes; None for the defaults.
        loop: Loop the animation forever (else play once).

    Returns:
        The ``meshcat.Visualizer`` showing the run (in Jupyter, ``.jupyter_cell()`` embeds it;
        ``.url()`` gives its address). For a page that needs no server, use
        :func:`save_replay` or :func:`vffnull.viz.replay.replay_html`.
    """
    rd = _as_replay_data(data)
    st = style or ViewerStyle()
    if viewer is None:
        if not _SHARED_LIVE or not _SHARED_LIVE[0].running:
            _SHARED_LIVE[:] = [LiveViewer(quiet=False).start()]
        viewer = _SHARED_LIVE[0]
    if isinstance(viewer, LiveViewer):
        if not viewer.running:
            viewer.start()
        vis = viewer.visualizer
    else:
        vis = viewer
    prefix = vis.path.lower().rstrip("/") + "/vffnull"
    _, cmds, _ = _replay_scene(rd, st, fps, prefix=prefix, loop=loop, shift_root=True)
    sink = _WindowSink(vis.window)
    for c in cmds:
        sink.send(c)
    return vis


def save_replay(
    path: str | os.PathLike[str],
    data: Any,
    *,
    fps: float = 30.0,
    style: ViewerStyle | None = None,
    loop: bool = True,
    compress: bool = True,
) -> Path:
    """Write a self-contained HTML page that plays the run.

    Same as :func:`vffnull.viz.replay.save_replay` (see there for the arguments).
    """
    from vffnull.viz.replay import save_replay as _save

    return _save(path, data, fps=fps, style=style, loop=loop, compress=compress)
