"""Figures of a simulated run, in the style of the paper's result plots.

:func:`save_figures` turns the time series of one run (the mapping stored in ``timeseries.npz``)
into PNG files: each task component against its reference, the tracking error, the joint angles,
the field torque ``tau_e`` on each joint, the clearance of each link to the nearest obstacle, and
a 2x3 overview of all of them.

Matplotlib is imported lazily inside :func:`save_figures` (with the non-interactive ``Agg``
backend), so that importing :mod:`vffnull` stays cheap and never opens a window.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from .errors import VffnullError

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["FIGURE_DPI", "LOG_ERROR_FLOOR", "save_figures"]

FIGURE_DPI = 120
"""Resolution of the written PNG files [dots per inch]."""

LOG_ERROR_FLOOR = 1e-12
"""The tracking-error norm is clipped from below at this value [m] on the log-scale panel."""

_SINGLE_SIZE = (8.0, 4.5)  # [in] at FIGURE_DPI: 960 x 540 px
_ERROR_SIZE = (8.0, 6.5)
_SUMMARY_SIZE = (16.0, 9.0)

_AXIS_INDEX = {"x": 0, "y": 1, "z": 2}


class _Series:
    """The validated arrays of a run that the figures need."""

    def __init__(self, series: Mapping[str, Any], task_axes: str) -> None:
        t = _get(series, "t", "(T,)")
        if t.ndim != 1 or t.shape[0] < 1:
            raise VffnullError(f"series['t'] has shape {t.shape}; expected shape (T,) with T >= 1")
        n_t = int(t.shape[0])
        self.t: NDArray[np.float64] = t.astype(float)

        self.x = _get_2d(series, "x", "(T, m)", n_t)
        m = int(self.x.shape[1])
        self.x_ref = _get_2d(series, "x_ref", "(T, m)", n_t, m)
        self.joint_angles = _get_2d(series, "joint_angles", "(T, n)", n_t)
        n = int(self.joint_angles.shape[1])
        self.tau_e = _get_2d(series, "tau_e", "(T, n)", n_t, n)
        self.joint_names = _get_names(series, "joint_names", "(n,)", n)
        self.clearance = _get_2d(series, "clearance", "(T, L)", n_t)
        n_links = int(self.clearance.shape[1])
        self.link_names = _get_names(series, "link_names", "(L,)", n_links)

        self.obstacle_position: NDArray[np.float64] | None = None
        if "obstacle_position" in series:
            obstacles = np.asarray(series["obstacle_position"], dtype=float)
            if obstacles.ndim != 3 or obstacles.shape[0] != n_t or obstacles.shape[2] != 3:
                raise VffnullError(
                    f"series['obstacle_position'] has shape {obstacles.shape}; "
                    f"expected shape (T, O, 3) with T = {n_t}"
                )
            self.obstacle_position = obstacles

        self.axes = _parse_task_axes(task_axes, m)


def _get(series: Mapping[str, Any], key: str, shape: str) -> NDArray[Any]:
    """Return ``series[key]`` as an array, or raise naming the key and its expected shape."""
    if key not in series:
        raise VffnullError(f"series is missing key {key!r}; expected an array of shape {shape}")
    return np.asarray(series[key])


def _get_2d(
    series: Mapping[str, Any], key: str, shape: str, n_t: int, width: int | None = None
) -> NDArray[np.float64]:
    """Return ``series[key]`` as a float array of shape ``(n_t, width)`` (any width if None)."""
    value = _get(series, key, shape)
    if value.ndim != 2 or value.shape[0] != n_t or (width is not None and value.shape[1] != width):
        expected = f"({n_t}, {'*' if width is None else width})"
        raise VffnullError(
            f"series[{key!r}] has shape {value.shape}; expected shape {shape} = {expected}"
        )
    try:
        return value.astype(float)
    except (TypeError, ValueError) as exc:
        raise VffnullError(f"series[{key!r}] is not numeric: {exc}") from exc


def _get_names(series: Mapping[str, Any], key: str, shape: str, count: int) -> list[str]:
    """Return ``series[key]`` as a list of ``count`` strings."""
    value = _get(series, key, shape)
    if value.ndim != 1 or value.shape[0] != count:
        raise VffnullError(
            f"series[{key!r}] has shape {value.shape}; expected shape {shape} = ({count},)"
        )
    return [str(name) for name in value.tolist()]


def _parse_task_axes(task_axes: str, m: int) -> list[str]:
    """Split ``task_axes`` ("xy", or "x,y,rz") into ``m`` distinct axis names."""
    if "," in task_axes:
        names = [name.strip() for name in task_axes.split(",")]
    else:
        names = list(task_axes.strip())
    if len(names) != m or any(not name for name in names):
        raise VffnullError(
            f"task_axes {task_axes!r} names {len(names)} axes but series['x'] has m = {m} "
            "task components; expected one axis name per component (e.g. 'xy' or 'x,y')"
        )
    if len(set(names)) != len(names):
        raise VffnullError(f"task_axes {task_axes!r} repeats an axis name")
    return names


def _file_stem(name: str) -> str:
    """A file-name-safe version of an axis name."""
    return re.sub(r"[^A-Za-z0-9_.-]", "_", name)


def _legend(ax: Axes, count: int) -> None:
    """Add a legend with as many columns as needed to stay compact."""
    ax.legend(loc="best", ncol=1 if count <= 5 else 2, framealpha=0.85)


def _plot_task(ax: Axes, s: _Series, index: int) -> None:
    """One task component and its reference (dashed)."""
    name = s.axes[index]
    ax.plot(s.t, s.x[:, index], label=f"{name} (actual)")
    ax.plot(s.t, s.x_ref[:, index], "--", color="black", label=f"{name}_ref (reference)")
    ax.set_xlabel("time [s]")
    ax.set_ylabel(f"{name} [m]")
    ax.set_title(f"Task component {name}")
    _legend(ax, 2)


def _plot_tasks_overlaid(ax: Axes, s: _Series) -> None:
    """All task components, each with its reference (dashed, same colour)."""
    for i, name in enumerate(s.axes):
        (line,) = ax.plot(s.t, s.x[:, i], label=name)
        ax.plot(s.t, s.x_ref[:, i], "--", color=line.get_color(), label=f"{name}_ref")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("task component [m]")
    ax.set_title("Task vs reference (dashed)")
    _legend(ax, 2 * len(s.axes))


def _error_norm_clipped(s: _Series) -> NDArray[np.float64]:
    """The tracking-error norm, clipped from below at :data:`LOG_ERROR_FLOOR`."""
    norm = np.linalg.norm(s.x - s.x_ref, axis=1)
    return np.clip(norm, LOG_ERROR_FLOOR, None)


def _plot_error_components(ax: Axes, s: _Series) -> None:
    """Each component of ``e = x - x_ref`` and its norm, linear scale."""
    error = s.x - s.x_ref
    for i, name in enumerate(s.axes):
        ax.plot(s.t, error[:, i], label=f"e_{name} = {name} - {name}_ref")
    ax.plot(s.t, np.linalg.norm(error, axis=1), color="black", label="||e||")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("tracking error [m]")
    ax.set_title("Tracking error e = x - x_ref")
    _legend(ax, len(s.axes) + 1)


def _plot_error_log(ax: Axes, s: _Series) -> None:
    """The tracking-error norm on a log scale."""
    ax.semilogy(s.t, _error_norm_clipped(s), color="black", label="||e||")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("||e|| [m] (log)")
    ax.set_title(f"Tracking error norm (log scale, clipped at {LOG_ERROR_FLOOR:g} m)")
    ax.grid(True, which="both", alpha=0.25)
    _legend(ax, 1)


def _plot_per_joint(
    ax: Axes, t: NDArray[np.float64], values: NDArray[np.float64], names: Sequence[str]
) -> None:
    """One line per joint, labelled by joint name."""
    for j, name in enumerate(names):
        ax.plot(t, values[:, j], label=name)
    ax.set_xlabel("time [s]")
    if names:
        _legend(ax, len(names))


def _plot_joint_angles(ax: Axes, s: _Series) -> None:
    _plot_per_joint(ax, s.t, s.joint_angles, s.joint_names)
    ax.set_ylabel("joint angle [rad] (prismatic: [m])")
    ax.set_title("Joint angles")


def _plot_field_torque(ax: Axes, s: _Series) -> None:
    _plot_per_joint(ax, s.t, s.tau_e, s.joint_names)
    ax.set_ylabel("tau_e [N m]")
    ax.set_title("Virtual-field torque tau_e on each joint")


def _plot_clearance(ax: Axes, s: _Series, eta0: float | None) -> None:
    """Each link's clearance; a "no obstacles" note when none is finite."""
    finite = np.isfinite(s.clearance)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("clearance [m]")
    ax.set_title("Link clearance to the nearest obstacle")
    if s.clearance.shape[1] == 0 or not finite.any():
        ax.text(
            0.5,
            0.5,
            "no obstacles",
            transform=ax.transAxes,
            ha="center",
            va="center",
            fontsize=16,
            color="dimgray",
        )
        ax.set_xlim(float(s.t[0]), float(s.t[-1]) if s.t[-1] > s.t[0] else float(s.t[0]) + 1.0)
        ax.set_yticks([])
        return
    count = 0
    for k, name in enumerate(s.link_names):
        if not finite[:, k].any():
            continue
        ax.plot(s.t, np.where(finite[:, k], s.clearance[:, k], np.nan), label=name)
        count += 1
    if eta0 is not None and math.isfinite(eta0):
        ax.axhline(eta0, color="tab:orange", linestyle="--", label="eta0 (field range)")
        count += 1
    ax.axhline(0.0, color="red", linestyle=":", linewidth=2.0, label="contact")
    _legend(ax, count + 1)


def _plot_tip_path(ax: Axes, s: _Series) -> None:
    """The tip path in the plane of the first two task components, with the obstacles."""
    ax.plot(s.x[:, 0], s.x[:, 1], label="tip")
    ax.plot(s.x_ref[:, 0], s.x_ref[:, 1], "--", color="black", label="reference")
    ax.plot(s.x[0, 0], s.x[0, 1], "o", color="tab:green", label="start")
    count = 3
    a, b = s.axes[0], s.axes[1]
    obstacles = s.obstacle_position
    if obstacles is not None and obstacles.shape[1] > 0 and a in _AXIS_INDEX and b in _AXIS_INDEX:
        ia, ib = _AXIS_INDEX[a], _AXIS_INDEX[b]
        for o in range(obstacles.shape[1]):
            ax.plot(
                obstacles[:, o, ia],
                obstacles[:, o, ib],
                color="tab:red",
                linewidth=2.5,
                alpha=0.6,
            )
            ax.plot(
                obstacles[-1, o, ia],
                obstacles[-1, o, ib],
                "X",
                color="tab:red",
                markersize=9,
                label="obstacle" if o == 0 else None,
            )
        count += 1
    ax.set_xlabel(f"{a} [m]")
    ax.set_ylabel(f"{b} [m]")
    ax.set_title("Tip path")
    ax.set_aspect("equal", adjustable="datalim")
    _legend(ax, count)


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
    * ``joint_angles.png``: each joint angle, labelled by joint name;
    * ``field_torque.png``: the virtual-field torque ``tau_e`` on each joint [N m];
    * ``clearance.png``: each link's clearance to the nearest obstacle [m], with lines at
      ``eta0`` ("eta0 (field range)") and at 0 ("contact"); when there is no finite clearance
      (no obstacles, or no links) the figure just says "no obstacles";
    * ``summary.png``: a 2x3 overview (task vs reference, log error, tip path, joint angles,
      field torque, clearance).

    Args:
        series: The run's time series (as in ``timeseries.npz``). Used keys: ``t`` (T,),
            ``x`` and ``x_ref`` (T, m), ``joint_angles`` and ``tau_e`` (T, n),
            ``joint_names`` (n,), ``clearance`` (T, L) (``inf`` where not computed),
            ``link_names`` (L,), and optionally ``obstacle_position`` (T, O, 3).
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
    s = _Series(series, task_axes)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    def heading(text: str) -> str:
        return f"{title}: {text}" if title else text

    written: list[Path] = []

    def save(fig: Figure, name: str, suptitle: str) -> None:
        try:
            fig.suptitle(heading(suptitle))
            path = out / name
            fig.savefig(path, dpi=FIGURE_DPI)
            written.append(path)
        finally:
            plt.close(fig)

    with plt.rc_context(
        {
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
        }
    ):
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
