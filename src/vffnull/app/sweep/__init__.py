"""vffnull.app.sweep: many runs of one scenario, on local processes or a Ray cluster, resumable.

A sweep file (:func:`load_sweep`) names a scenario and the ``--set`` keys to vary: a ``[grid]``
(the cartesian product) and ``[random]`` samples (:class:`Uniform`, :class:`Normal`), expanded
into runs by :func:`expand`. :func:`run_sweep` checks every run before any starts
(:func:`check_points`), runs those its folder does not hold yet (:func:`pool_results` on
local processes, :func:`ray_results` on Ray; each run is :func:`execute`, a normal run), and
writes ``runs/<id>/``, ``sweep.csv``, ``sweep.json`` and ``sweep.png``.

The modules: :mod:`.spec` (the file), :mod:`.distributions`, :mod:`.values` (TOML text of a
value), :mod:`.expand` (the runs), :mod:`.checks`, :mod:`.task` (one run in a worker),
:mod:`.pool` and :mod:`.ray_pool` (the executors), :mod:`.folder` (the output folder, resume,
atomic writes), :mod:`.report` (rows, CSV, JSON), :mod:`.plot` (the figure), :mod:`.progress`
and :mod:`.command` (``vffnull sweep``).
"""

from vffnull.app.sweep.checks import check_points
from vffnull.app.sweep.command import (
    EXIT_INTERRUPTED,
    EXIT_NOT_OK,
    SweepOutcome,
    default_workers,
    format_outcome,
    run_sweep,
    sweep_command,
)
from vffnull.app.sweep.distributions import Distribution, Normal, Uniform
from vffnull.app.sweep.expand import SweepPoint, draw_samples, expand, run_id
from vffnull.app.sweep.folder import RECORD, SweepFolder
from vffnull.app.sweep.plot import METRICS, sweep_figure
from vffnull.app.sweep.pool import pool_results
from vffnull.app.sweep.progress import SweepProgress
from vffnull.app.sweep.ray_pool import INSTALL_HINT, connect_ray, import_ray, ray_results
from vffnull.app.sweep.report import (
    PENDING,
    columns,
    csv_text,
    json_text,
    make_row,
    summary_scalars,
)
from vffnull.app.sweep.spec import MAX_RUNS, SweepError, SweepSpec, load_sweep, shipped_scenarios
from vffnull.app.sweep.task import RunResult, RunTask, execute, ignore_sigint, load_run
from vffnull.app.sweep.values import cell, freeze, thaw, toml_value

__all__ = [
    "EXIT_INTERRUPTED",
    "EXIT_NOT_OK",
    "INSTALL_HINT",
    "MAX_RUNS",
    "METRICS",
    "PENDING",
    "RECORD",
    "Distribution",
    "Normal",
    "RunResult",
    "RunTask",
    "SweepError",
    "SweepFolder",
    "SweepOutcome",
    "SweepPoint",
    "SweepProgress",
    "SweepSpec",
    "Uniform",
    "cell",
    "check_points",
    "columns",
    "connect_ray",
    "csv_text",
    "default_workers",
    "draw_samples",
    "execute",
    "expand",
    "format_outcome",
    "freeze",
    "ignore_sigint",
    "import_ray",
    "json_text",
    "load_run",
    "load_sweep",
    "make_row",
    "pool_results",
    "ray_results",
    "run_id",
    "run_sweep",
    "shipped_scenarios",
    "summary_scalars",
    "sweep_command",
    "sweep_figure",
    "thaw",
    "toml_value",
]
