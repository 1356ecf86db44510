"""``sweep.png``: the main metrics of every run against each swept key.

One row of panels per metric (min clearance [m], max tip error after settle [m], max |tau_e|
[N m]), one column per swept key. A numeric key is its value; an array key drawn at random
(``robot.q0``) is its distance from the distribution's mean (or the middle of a uniform range);
any other key (strings, booleans, arrays on a grid) is a category. Runs that ended ok are
dots, the others red crosses (where they have the metric).
"""

from __future__ import annotations

import io
import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from vffnull.app.sweep.values import cell

__all__ = ["METRICS", "sweep_figure"]

#: (summary key, axis label) of each row of panels
METRICS = (
    ("min_clearance_m", "min clearance [m]"),
    ("max_tracking_error_after_settle_m", "max tip error\nafter settle [m]"),
    ("max_abs_field_torque_Nm", "max |tau_e| [N m]"),
)


def _number(x: Any) -> bool:
    return isinstance(x, int | float) and not isinstance(x, bool)


def _axis(
    key: str, values: Sequence[Any], centre: Any
) -> tuple[list[float], list[str] | None, str]:
    """x positions, category labels (or None) and the axis label of one key."""
    if all(_number(v) for v in values):
        return [float(v) for v in values], None, key
    vectors = all(isinstance(v, list) and all(_number(x) for x in v) for v in values)
    if vectors and isinstance(centre, tuple | list):
        ref = np.asarray(centre, dtype=float)
        return [float(np.linalg.norm(np.asarray(v) - ref)) for v in values], None, f"|{key} - mean|"
    labels: dict[str, int] = {}
    xs = [float(labels.setdefault(cell(v), len(labels))) for v in values]
    short = [t if len(t) <= 18 else t[:15] + "..." for t in labels]
    return xs, short, key


def sweep_figure(
    keys: Sequence[str],
    centres: Mapping[str, Any],
    rows: Sequence[Mapping[str, Any]],
    title: str,
) -> bytes:
    """The PNG bytes of the figure.

    Args:
        keys: The swept keys.
        centres: Each random key's mean (or middle), for array values.
        rows: The sweep's rows (pending ones are left out).
        title: The figure's title.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    done = [r for r in rows if r["summary"]]
    ncols = max(len(keys), 1)
    fig = Figure(figsize=(min(3.4 * ncols, 20.0) + 0.8, 7.6))
    fig.subplots_adjust(left=0.8 / (min(3.4 * ncols, 20.0) + 0.8) + 0.04, right=0.98, top=0.93,
                        bottom=0.09, wspace=0.3, hspace=0.35)  # fmt: skip
    FigureCanvasAgg(fig)
    axes = fig.subplots(len(METRICS), ncols, squeeze=False)
    good = [r["status"] == "ok" for r in done]
    for j, key in enumerate(keys):
        xs, labels, xlabel = _axis(key, [r["values"][key] for r in done], centres.get(key))
        for i, (metric, ylabel) in enumerate(METRICS):
            ax = axes[i][j]
            ys = [r["summary"].get(metric) for r in done]
            for ok, marker, color, name in ((True, "o", "C0", "ok"), (False, "x", "C3", "not ok")):
                pts = [
                    (x, y)
                    for x, y, g in zip(xs, ys, good, strict=True)
                    if g == ok and y is not None and math.isfinite(y)
                ]
                if pts:
                    px, py = zip(*pts, strict=True)
                    ax.plot(px, py, marker, color=color, ms=4, alpha=0.75, label=name)
            finite = [y for y in ys if y is not None and math.isfinite(y)]
            if finite and min(finite) > 0 and max(finite) / min(finite) > 1e3:
                ax.set_yscale("log")
            if not finite:
                ax.text(0.5, 0.5, "no run has this figure", ha="center", va="center",
                        transform=ax.transAxes, color="0.5")  # fmt: skip
            if labels is not None:
                ax.set_xticks(range(len(labels)), labels, rotation=20, fontsize=7)
            ax.grid(True, alpha=0.3)
            if i == len(METRICS) - 1:
                ax.set_xlabel(xlabel)
            if j == 0:
                ax.set_ylabel(ylabel)
    if not all(good) and axes[0][0].get_legend_handles_labels()[0]:
        axes[0][0].legend(fontsize=7)
    fig.suptitle(title)
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=110)
    return buffer.getvalue()
