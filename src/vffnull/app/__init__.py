"""vffnull.app: assembling and running a scenario, and what a run leaves behind.

This layer sits outside the data flow and only assembles it: :func:`build_run` turns a
:class:`~vffnull.scenario.Scenario` into a :class:`Run` (robot, obstacles, field, controller),
:func:`run_scenario` simulates it and writes its outputs (:func:`write_outputs`: one set of
files in an :class:`OutputFolder`, ``summary.json`` from :func:`compute_summary` last,
``replay.html`` from :func:`replay_page`), and :class:`LiveBridge` feeds a live meshcat view.

The ``vffnull`` command line is :mod:`vffnull.app.cli` (not imported here). Because the
command's entry point lives in this package, the names below are imported when first used,
as in :mod:`vffnull` itself: importing the package must not take Pinocchio's import time
before the command has installed its handlers of Ctrl-C and SIGTERM.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from vffnull.app.live_bridge import LiveBridge
    from vffnull.app.outputs import OutputError, OutputFolder
    from vffnull.app.replay_bridge import reference_points, replay_data, replay_page, write_replay
    from vffnull.app.run import Run
    from vffnull.app.runner import RunOutput, build_run, run_scenario, simulate_run, write_outputs
    from vffnull.app.summary import compute_summary, package_versions

_LAZY = {
    "LiveBridge": "live_bridge",
    "OutputError": "outputs",
    "OutputFolder": "outputs",
    "Run": "run",
    "RunOutput": "runner",
    "build_run": "runner",
    "compute_summary": "summary",
    "package_versions": "summary",
    "reference_points": "replay_bridge",
    "replay_data": "replay_bridge",
    "replay_page": "replay_bridge",
    "run_scenario": "runner",
    "simulate_run": "runner",
    "write_outputs": "runner",
    "write_replay": "replay_bridge",
}

__all__ = [
    "LiveBridge",
    "OutputError",
    "OutputFolder",
    "Run",
    "RunOutput",
    "build_run",
    "compute_summary",
    "package_versions",
    "reference_points",
    "replay_data",
    "replay_page",
    "run_scenario",
    "simulate_run",
    "write_outputs",
    "write_replay",
]


def __getattr__(name: str) -> Any:
    """Import the public names when first used (see the module docstring)."""
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'vffnull.app' has no attribute {name!r}")
    return getattr(importlib.import_module(f".{module}", __name__), name)
