"""The panels of the figures: one function a plot, drawing into a given matplotlib ``Axes``."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from vffnull.viz.plots.series import _Series

if TYPE_CHECKING:
    from matplotlib.axes import Axes

__all__ = ["LOG_ERROR_FLOOR"]

LOG_ERROR_FLOOR = 1e-12
"""The tracking-error norm is clipped from below at this value [m] on the log-scale panel."""

_AXIS_INDEX = {"x": 0, "y": 1, "z": 2}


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
    from matplotlib.ticker import LogFormatter

    ax.semilogy(s.t, _error_norm_clipped(s), color="black", label="||e||")
    # plain "1e-05" labels: matplotlib's default log labels are mathtext, which the figures
    # turn off (names from the user's files are shown as written)
    ax.yaxis.set_major_formatter(LogFormatter(base=10.0))
    # minor ticks labelled only when the axis spans about a decade or less (no power of 10
    # may be in view then: without them, no label at all)
    ax.yaxis.set_minor_formatter(LogFormatter(base=10.0, labelOnlyBase=False))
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


#: how far beyond the joint angles' own range [fraction of it] a joint limit is still shown
_LIMIT_VIEW = 0.5
#: the shading beyond a joint's limits
_LIMIT_ALPHA = 0.35


def _plot_joint_angles(ax: Axes, s: _Series) -> None:
    """Each joint angle; with ``joint_limits``, each joint's range in its colour: dashed lines
    at its limits (in gray for a limit several joints share), and the stretches where the
    joint is beyond one filled between the limit and the curve (so that with many joints a
    shading says which joint, and when), the view kept near the angles (limits farther than
    :data:`_LIMIT_VIEW` of their span are out of view). A joint without limits (continuous) is
    drawn unwrapped, without jumps of 2 pi."""
    limits = s.joint_limits
    angles = s.joint_angles
    if limits is not None and angles.shape[0] > 1:
        free = ~np.isfinite(limits).any(axis=1)
        if free.any() and np.all(np.isfinite(angles[:, free])):
            angles = angles.copy()
            angles[:, free] = np.unwrap(angles[:, free], axis=0)
    _plot_per_joint(ax, s.t, angles, s.joint_names)
    ax.set_ylabel("joint angle [rad] (prismatic: [m])")
    ax.set_title("Joint angles")
    finite = angles[np.isfinite(angles)]
    if limits is None or not np.isfinite(limits).any() or finite.size == 0:
        return
    low, high = float(finite.min()), float(finite.max())
    reach = _LIMIT_VIEW * max(high - low, 0.2)
    view_low, view_high = low, high
    for lower, upper in limits:
        for bound in (lower, upper):
            if math.isfinite(bound) and low - reach <= bound <= high + reach:
                view_low, view_high = min(view_low, bound), max(view_high, bound)
    pad = 0.05 * max(view_high - view_low, 0.2)
    bottom, top = view_low - pad, view_high + pad
    lines = ax.get_lines()
    bounds = [float(b) for b in limits.ravel() if math.isfinite(b)]
    drawn, filled = set(), False
    for j, (lower, upper) in enumerate(limits):
        color = lines[j].get_color() if j < len(lines) else "gray"
        angle = angles[:, j]
        for bound, beyond in ((upper, angle > upper), (lower, angle < lower)):
            if not math.isfinite(bound):
                continue
            if bottom < bound < top and bound not in drawn:
                # (a limit that several joints share is drawn once, in gray: no joint's colour)
                shared = bounds.count(float(bound)) > 1
                ax.axhline(bound, color="dimgray" if shared else color, linestyle="--",
                           linewidth=1.0)  # fmt: skip
                drawn.add(float(bound))
            if np.any(beyond):
                filled = True
                ax.fill_between(
                    s.t, angle, bound, where=beyond, interpolate=True, color=color,
                    alpha=_LIMIT_ALPHA, linewidth=0,
                )  # fmt: skip
    ax.set_ylim(bottom, top)
    # the title says what is drawn: limits in view (and whether they coincide), fills
    notes = ["dashed: limits" if drawn else "limits out of view"]
    if filled:
        notes.append("filled: beyond")
    ax.set_title("Joint angles (" + "; ".join(notes) + ")")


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
        # (reference lines in black and gray: the links' curves take the colour cycle)
        ax.axhline(eta0, color="0.35", linestyle="--", label="eta0 (field range)")
        count += 1
    ax.axhline(0.0, color="black", linestyle=":", linewidth=2.0, label="contact")
    _legend(ax, count + 1)


def _plot_tip_path(ax: Axes, s: _Series) -> None:
    """The tip path in the plane of the first two task components, with the obstacles."""
    ax.plot(s.x[:, 0], s.x[:, 1], label="tip")
    ref = s.x_ref[:, :2]
    if ref.shape[0] and np.all(ref == ref[0]):  # a set point: a line of no length shows nothing
        ax.plot(ref[0, 0], ref[0, 1], "+", color="black", markersize=14, markeredgewidth=2,
                label="reference (set point)")  # fmt: skip
    else:
        ax.plot(ref[:, 0], ref[:, 1], "--", color="black", label="reference")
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
