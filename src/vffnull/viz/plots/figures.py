"""The PNG files of one run (:func:`save_figures`): single panels and the 2x3 overview."""

from __future__ import annotations

import io
import re
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from vffnull.viz.files import write_atomic
from vffnull.viz.plots.panels import (
    _plot_clearance,
    _plot_error_components,
    _plot_error_log,
    _plot_field_torque,
    _plot_joint_angles,
    _plot_task,
    _plot_tasks_overlaid,
    _plot_tip_path,
)
from vffnull.viz.plots.series import _Series

if TYPE_CHECKING:
    from matplotlib.figure import Figure
    from matplotlib.typing import RcKeyType

__all__ = ["FIGURE_DPI", "render_figures", "save_figures"]

#: the figures' matplotlib settings
STYLE: dict[RcKeyType, Any] = {
    "font.size": 11,
    "axes.titlesize": 12,
    "axes.labelsize": 11,
    "legend.fontsize": 9,
    "xtick.labelsize": 10,
    "ytick.labelsize": 10,
    "figure.titlesize": 13,
    "axes.grid": True,
    "grid.alpha": 0.35,
    "lines.linewidth": 1.6,
    # names and titles come from the user's files: "$" is a character, not mathtext (so the
    # panels give their axes plain tick labels where matplotlib's would be mathtext)
    "text.parse_math": False,
}

FIGURE_DPI = 120
"""Resolution of the written PNG files [dots per inch]."""

_SINGLE_SIZE = (8.0, 4.5)  # [in] at FIGURE_DPI: 960 x 540 px
_ERROR_SIZE = (8.0, 6.5)
_SUMMARY_SIZE = (16.0, 9.0)


def _file_stem(name: str) -> str:
    """A file-name-safe version of an axis name."""
    return re.sub(r"[^A-Za-z0-9_.-]", "_", name)


def save_figures(
    series: Mapping[str, np.ndarray],
    out_dir: str | Path,
    *,
    task_axes: str,
    eta0: float | None,
    title: str = "",
) -> list[Path]:
    """Write the result figures of one run as PNG files.

    The files written into ``out_dir`` (created if missing), in the order returned, are:

    * ``task_<axis>.png`` for each task axis: the component against its reference (dashed);
    * ``tracking_error.png``: each component of ``e = x - x_ref`` and ``||e||`` [m], and a
      second panel with ``||e||`` on a log scale (clipped at :data:`LOG_ERROR_FLOOR`);
    * ``joint_angles.png``: each joint angle, labelled by joint name, with each joint's
      range (``joint_limits``) as bands of its colour: dashed at its limits, shaded beyond;
    * ``field_torque.png``: the virtual-field torque ``tau_e`` on each joint [N m];
    * ``clearance.png``: each link's clearance to the nearest obstacle [m], with lines at
      ``eta0`` ("eta0 (field range)") and at 0 ("contact"); when there is no finite clearance
      (no obstacles, or no links) the figure just says "no obstacles";
    * ``summary.png``: a 2x3 overview (task vs reference, log error, tip path, joint angles,
      field torque, clearance).

    Each file is written atomically (see :mod:`vffnull.viz.files`).

    Args:
        series: The run's time series (as in ``timeseries.npz``). Used keys: ``t`` (T,),
            ``x`` and ``x_ref`` (T, m), ``joint_angles`` and ``tau_e`` (T, n),
            ``joint_names`` (n,), ``clearance`` (T, L) (``inf`` where not computed),
            ``link_names`` (L,), and optionally ``obstacle_position`` (T, O, 3) and
            ``joint_limits`` (n, 2) (each joint's lower and upper limit [rad or m], +-inf
            for a joint without limits).
        out_dir: Directory to write the PNG files into.
        task_axes: One name per task component, as a string of single letters (``"xy"``) or
            comma separated (``"x,y,rz"``); names the ``task_<axis>.png`` files and labels.
        eta0: The range of the virtual force field [m], drawn on the clearance plot; ``None``
            to omit the line.
        title: Optional run title, prefixed to each figure's title.

    Returns:
        The paths of the written PNG files.

    Raises:
        VffnullError: If a used key is missing, an array has an inconsistent shape (the
            message names the key and the expected shape), or ``task_axes`` does not name one
            axis per task component.
    """
    figures = render_figures(series, task_axes=task_axes, eta0=eta0, title=title)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    return [write_atomic(out / name, png).path for name, png in figures]


def render_figures(
    series: Mapping[str, np.ndarray],
    *,
    task_axes: str,
    eta0: float | None,
    title: str = "",
) -> list[tuple[str, bytes]]:
    """The figures of :func:`save_figures` as (file name, PNG bytes), in the same order.

    Nothing is written: the caller chooses where and how (the runner writes them atomically
    as part of an output set).
    """
    s = _Series(series, task_axes)

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    def heading(text: str) -> str:
        return f"{title}: {text}" if title else text

    written: list[tuple[str, bytes]] = []

    def save(fig: Figure, name: str, suptitle: str) -> None:
        try:
            fig.suptitle(heading(suptitle))
            buffer = io.BytesIO()
            fig.savefig(buffer, format="png", dpi=FIGURE_DPI)
            written.append((name, buffer.getvalue()))
        finally:
            plt.close(fig)

    with plt.rc_context(STYLE):
        for i, name in enumerate(s.axes):
            fig, ax = plt.subplots(figsize=_SINGLE_SIZE, layout="constrained")
            _plot_task(ax, s, i)
            save(fig, f"task_{_file_stem(name)}.png", f"task {name}")

        fig, (ax_lin, ax_log) = plt.subplots(
            2, 1, figsize=_ERROR_SIZE, sharex=True, layout="constrained"
        )
        _plot_error_components(ax_lin, s)
        _plot_error_log(ax_log, s)
        ax_lin.set_xlabel("")
        save(fig, "tracking_error.png", "tracking error")

        fig, ax = plt.subplots(figsize=_SINGLE_SIZE, layout="constrained")
        _plot_joint_angles(ax, s)
        save(fig, "joint_angles.png", "joint angles")

        fig, ax = plt.subplots(figsize=_SINGLE_SIZE, layout="constrained")
        _plot_field_torque(ax, s)
        save(fig, "field_torque.png", "field torque")

        fig, ax = plt.subplots(figsize=_SINGLE_SIZE, layout="constrained")
        _plot_clearance(ax, s, eta0)
        save(fig, "clearance.png", "clearance")

        fig, grid = plt.subplots(2, 3, figsize=_SUMMARY_SIZE, layout="constrained")
        _plot_tasks_overlaid(grid[0, 0], s)
        _plot_error_log(grid[0, 1], s)
        grid[0, 1].set_title("Tracking error norm (log)")
        if len(s.axes) >= 2:
            _plot_tip_path(grid[0, 2], s)
        else:
            _plot_error_components(grid[0, 2], s)
        _plot_joint_angles(grid[1, 0], s)
        _plot_field_torque(grid[1, 1], s)
        grid[1, 1].set_title("Field torque tau_e")
        _plot_clearance(grid[1, 2], s, eta0)
        grid[1, 2].set_title("Link clearance")
        save(fig, "summary.png", "summary")

    return written
