"""Figures of a simulated run, in the style of the paper's result plots.

:func:`save_figures` turns the time series of one run (the mapping stored in ``timeseries.npz``)
into PNG files: each task component against its reference, the tracking error, the joint angles,
the field torque ``tau_e`` on each joint, the clearance of each link to the nearest obstacle, and
a 2x3 overview of all of them.

Matplotlib is imported lazily inside :func:`save_figures` (with the non-interactive ``Agg``
backend), so that importing :mod:`vffnull` stays cheap and never opens a window.
"""

from vffnull.viz.plots.figures import FIGURE_DPI, render_figures, save_figures
from vffnull.viz.plots.panels import LOG_ERROR_FLOOR

__all__ = ["FIGURE_DPI", "LOG_ERROR_FLOOR", "render_figures", "save_figures"]
