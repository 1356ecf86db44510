"""Show a run live in meshcat while it is simulated (``vffnull run --live``).

Only vffnull's side: which of a tick's values the viewer shows. The scene is built by meshcat and
Pinocchio (see :mod:`vffnull.viz.viewer.recorder`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from vffnull.app.run import Run
    from vffnull.sim.simulator import TickInfo
    from vffnull.viz.viewer import LiveViewer

__all__ = ["LiveBridge"]


class LiveBridge:
    """Feeds the simulation's ticks to a loopback-only :class:`~vffnull.viz.viewer.LiveViewer`.

    The server starts in the constructor (its URL is printed) and stops in :meth:`close`;
    use it as a context manager so that it stops however the run ends.

    Args:
        run: The assembled run.
        speed: Playback speed: 1 plays in real time (when the simulation keeps up).
        rate: Largest number of drawn frames per second of simulated time [1/s].
    """

    def __init__(self, run: Run, *, speed: float = 1.0, rate: float = 30.0) -> None:
        from vffnull.viz.viewer import LiveViewer, ObstacleShape

        self.run = run
        self.speed = speed
        self.rate = rate
        self._rows = list(run.robot.task.rows)
        self.viewer: LiveViewer = LiveViewer().start()
        try:
            shapes = [
                ObstacleShape(o.name, o.shape, o.radius, o.length, o.size, spec.color)  # type: ignore[arg-type]
                for o, spec in zip(run.obstacles, run.scenario.obstacles, strict=True)
            ]
            self.viewer.load(run.robot.model, run.robot.visual_model, shapes)
        except BaseException:
            self.viewer.close()
            raise

    def __enter__(self) -> LiveBridge:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def on_tick(self, info: TickInfo) -> None:
        """Draw the tick if the viewer is due (at most ``rate`` frames per simulated second)."""
        if not self.viewer.due(info.t, self.rate):
            return
        from vffnull.viz.viewer import OverlayFrame

        step = info.step
        reference = np.array(step.terms.tip_position, dtype=float, copy=True)
        reference[self._rows] = info.x_ref
        overlays = None
        field = step.field
        if field is not None and field.eta.size:
            overlays = OverlayFrame(
                witness_link=field.witness_link.reshape(-1, 3),
                witness_obstacle=field.witness_obstacle.reshape(-1, 3),
                force=field.force.reshape(-1, 3),
                active=(field.eta <= self.run.field.params.eta0).reshape(-1),
            )
        self.viewer.tick(
            info.t,
            info.q,
            info.obstacle_positions,
            reference,
            overlays,
            rate=self.rate,
            speed=self.speed,
        )

    def close(self) -> None:
        """Stop the meshcat server."""
        self.viewer.close()
