"""vffnull.app: assembling and running a scenario, and what a run leaves behind.

This layer sits outside the data flow and only assembles it: :func:`build_run` turns a
:class:`~vffnull.scenario.Scenario` into a :class:`Run` (robot, obstacles, field, controller),
:func:`run_scenario` simulates it and writes its outputs (:func:`write_outputs`:
``summary.json`` from :func:`compute_summary`, ``timeseries.npz``, figures, ``replay.html``
through :func:`write_replay`), and :class:`LiveBridge` feeds a live meshcat view.

The ``vffnull`` command line is :mod:`vffnull.app.cli` (not imported here).
"""

from vffnull.app.live_bridge import LiveBridge
from vffnull.app.replay_bridge import reference_points, replay_data, write_replay
from vffnull.app.run import Run
from vffnull.app.runner import RunOutput, build_run, run_scenario, simulate_run, write_outputs
from vffnull.app.summary import compute_summary, package_versions

__all__ = [
    "LiveBridge",
    "Run",
    "RunOutput",
    "build_run",
    "compute_summary",
    "package_versions",
    "reference_points",
    "replay_data",
    "run_scenario",
    "simulate_run",
    "write_outputs",
    "write_replay",
]
