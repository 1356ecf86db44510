"""From a finished run to the 3-D view: :class:`~vffnull.viz.viewer.ReplayData` and replay.html.

Only vffnull's side: which logged series the replay shows (the reference, the pairs within
``eta0``). The scene is built by meshcat and Pinocchio (see :mod:`vffnull.viz.viewer.recorder`).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from vffnull.app.run import Run
    from vffnull.viz.viewer import ReplayData

__all__ = ["reference_points", "replay_data", "replay_page", "run_ending", "write_replay"]


def reference_points(run: Run, series: Mapping[str, np.ndarray]) -> np.ndarray:
    """World points of the tip's reference, (T, 3) [m].

    The task's components come from ``x_ref``; the components the task does not control
    (z for a planar "xy" task) are the tip's own.
    """
    points = np.array(series["tip_position"], dtype=float, copy=True)
    points[:, list(run.robot.task.rows)] = series["x_ref"]
    return points


def replay_data(run: Run, series: Mapping[str, np.ndarray], ending: str = "") -> ReplayData:
    """The replay of a run: robot, obstacles, reference and the field's pairs within eta0.

    Args:
        run: The assembled run.
        series: Its logged time series (see :class:`~vffnull.sim.log.RunLog`).
        ending: How the run ended, if not at its duration (see :func:`run_ending`).
    """
    from vffnull.viz.viewer import ObstacleTrack, Overlays, ReplayData

    t = np.asarray(series["t"], dtype=float)
    n_t = t.shape[0]
    obstacles = [
        ObstacleTrack(
            name=o.name,
            shape=o.shape,  # type: ignore[arg-type]
            radius=o.radius,
            length=o.length,
            size=o.size,
            positions=series["obstacle_position"][:, k, :],
            color=spec.color,  # (None unless the scenario gives one: the viewer's own colour)
        )
        for k, (o, spec) in enumerate(zip(run.obstacles, run.scenario.obstacles, strict=True))
    ]
    overlays = None
    n_links, n_obs = run.field.n_links, len(run.obstacles)
    if n_links and n_obs:
        eta = series["eta"].reshape(n_t, n_links * n_obs)
        names = tuple(f"{link}-{o.name}" for link in run.field.link_names for o in run.obstacles)
        overlays = Overlays(
            witness_link=series["witness_link"].reshape(n_t, -1, 3),
            witness_obstacle=series["witness_obstacle"].reshape(n_t, -1, 3),
            force=series["force"].reshape(n_t, -1, 3),
            active=np.isfinite(eta) & (eta <= run.field.params.eta0),
            pair_names=names,
        )
    return ReplayData(
        model=run.robot.model,
        visual_model=run.robot.visual_model,
        t=t,
        q=series["q"],
        obstacles=obstacles,
        reference=reference_points(run, series),
        overlays=overlays,
        title=f"{run.scenario.name}: {run.scenario.description}".rstrip(": "),
        ending=ending,
    )


def run_ending(summary: Mapping[str, object]) -> str:
    """How a run ended, for its replay's legend: ``""`` for ``ok``, else its status, time and
    error (``"diverged at t = 0.004 s: ..."``)."""
    status = summary.get("status")
    if status == "ok" or status is None:
        return ""
    error = str(summary.get("error") or "")
    if error.startswith("t = "):  # (the error names the time itself)
        return f"{status} at {error}"
    if error.startswith(f"{status} "):  # ("interrupted at t = ...")
        return error
    t = summary.get("simulated_s")
    when = f" at t = {t:.6g} s" if isinstance(t, float | int) else ""
    return f"{status}{when}" + (f": {error}" if error else "")


def replay_page(run: Run, series: Mapping[str, np.ndarray], ending: str = "") -> str:
    """The run's self-contained replay page as text (see :func:`vffnull.viz.replay.replay_html`;
    ``ending``: see :func:`replay_data`)."""
    from vffnull.viz.replay import replay_html

    return replay_html(replay_data(run, series, ending))


def write_replay(run: Run, series: Mapping[str, np.ndarray], path: Path, ending: str = "") -> Path:
    """Write the run's self-contained replay page (see :func:`vffnull.viz.replay.save_replay`;
    ``ending``: see :func:`replay_data`)."""
    from vffnull.viz.replay import save_replay

    return save_replay(path, replay_data(run, series, ending))
