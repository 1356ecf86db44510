"""A meshcat viewer fed step by step while a simulation runs.

The scene's commands are built as for a replay (:mod:`.recorder`) and sent through meshcat's own
``ViewerWindow``; kept here: the loopback-only server (:mod:`.server`), the pacing to real time
and the throttling to a draw rate, which ``meshcat.Visualizer`` leaves to its caller.
"""

from __future__ import annotations

import atexit
import contextlib
import math
import subprocess
import tempfile
import time
from collections.abc import Callable, Sequence
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike

from vffnull.viz.camera import CameraView
from vffnull.viz.viewer.animation import sample_frames
from vffnull.viz.viewer.commands import ViewerError, _WindowSink
from vffnull.viz.viewer.data import ObstacleShape, OverlayFrame, _as_replay_data
from vffnull.viz.viewer.framing import _camera_commands, _reach_commands
from vffnull.viz.viewer.scene import _Scene
from vffnull.viz.viewer.server import _connect, _kill_group, _read_urls, _spawn_server
from vffnull.viz.viewer.style import ViewerStyle, format_force_scale

__all__ = ["LiveViewer"]


class LiveViewer:
    """A meshcat viewer fed step by step while a simulation runs.

    Starts its own meshcat server subprocess bound to 127.0.0.1 (free ports are scanned from
    ``zmq_port`` and ``web_port``), prints the page's URL, and stops the server (its whole
    process group) on :meth:`close`, on leaving a ``with`` block however it is left, at
    interpreter exit, and by itself within a second if this process dies.

    Example::

        with LiveViewer() as lv:
            lv.load(model, visual_model, obstacles)
            for k in range(len(t)):  # the simulation loop
                ...
                if lv.due(t[k]):  # 30 draws per simulated second, in real time
                    lv.tick(t[k], q[k], obstacle_positions[k], reference[k], overlays_k)

    Args:
        zmq_port: First port tried for the ZMQ command socket.
        web_port: First port tried for the web page.
        style: Colours and sizes; None for the defaults (force scale 0.01 m/N if unset).
        quiet: Do not print the URL.
        startup_timeout: Time allowed for the server to start [s].
        reply_timeout: Time allowed for the server to acknowledge one command [s].
    """

    def __init__(
        self,
        *,
        zmq_port: int = 6000,
        web_port: int = 7000,
        style: ViewerStyle | None = None,
        quiet: bool = False,
        startup_timeout: float = 30.0,
        reply_timeout: float = 10.0,
    ) -> None:
        self.zmq_port = int(zmq_port)
        self.web_port = int(web_port)
        self.style = style or ViewerStyle()
        self.quiet = quiet
        self.startup_timeout = float(startup_timeout)
        self.reply_timeout = float(reply_timeout)
        self.process: subprocess.Popen[bytes] | None = None
        self._log: Any = None
        self._vis: Any = None
        self._url = ""
        self._zmq_url = ""
        self._scene: _Scene | None = None
        self._visible: dict[str, bool] = {}
        self._framed = False
        self._camera: CameraView | Literal["auto"] | None = "auto"
        self._atexit: Callable[[], None] | None = None
        self._pace: tuple[float, float] | None = None  # (sim time, wall time) at the first tick
        self._last_tick: float | None = None

    # lifecycle -----------------------------------------------------------------------------
    @property
    def running(self) -> bool:
        """Whether the server subprocess is alive."""
        return self.process is not None and self.process.poll() is None

    @property
    def url(self) -> str:
        """The web page's URL (``http://127.0.0.1:<port>/static/``)."""
        return self._url

    @property
    def zmq_url(self) -> str:
        """The server's ZMQ command URL."""
        return self._zmq_url

    @property
    def visualizer(self) -> Any:
        """The ``meshcat.Visualizer`` connected to the server."""
        if self._vis is None:
            raise ViewerError("the live viewer is not started")
        return self._vis

    def start(self) -> LiveViewer:
        """Start the server and connect to it (no-op if running). Returns ``self``."""
        if self.running:
            return self
        self._log = tempfile.TemporaryFile()  # noqa: SIM115 (closed in close())
        self.process = _spawn_server(self.zmq_port, self.web_port, self._log)
        self._atexit = self.close
        atexit.register(self._atexit)
        try:
            lines = _read_urls(self.process, self.startup_timeout, self._log)
            self._zmq_url = lines["zmq_url"]
            self._url = lines["web_url"]
            self._vis = _connect(self._zmq_url, self.reply_timeout)
        except BaseException:
            self.close()
            raise
        if not self.quiet:
            print(f"vffnull live viewer: {self._url}", flush=True)
        return self

    def close(self) -> None:
        """Disconnect and stop the server's process group (idempotent)."""
        if self._atexit is not None:
            atexit.unregister(self._atexit)
            self._atexit = None
        if self._vis is not None:
            with contextlib.suppress(Exception):
                self._vis.window.zmq_socket.close(linger=0)
            self._vis = None
        proc = self.process
        if proc is not None:
            if proc.poll() is None:
                _kill_group(proc)
            if proc.stdout is not None:
                with contextlib.suppress(OSError):
                    proc.stdout.close()
        if self._log is not None:
            with contextlib.suppress(OSError):
                self._log.close()
            self._log = None
        self._scene = None

    def __enter__(self) -> LiveViewer:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __del__(self) -> None:
        with contextlib.suppress(Exception):
            if self.process is not None and self.process.poll() is None:
                _kill_group(self.process)

    # drawing -------------------------------------------------------------------------------
    def _sink(self) -> _WindowSink:
        if not self.running or self._vis is None:
            raise ViewerError("the live viewer is not running")
        return _WindowSink(self._vis.window)

    def send(self, commands: Sequence[dict[str, Any]]) -> None:
        """Send lowered meshcat commands (dicts) to the viewer."""
        sink = self._sink()
        for c in commands:
            sink.send(c)

    def load(
        self,
        model: Any,
        visual_model: Any,
        obstacles: Sequence[ObstacleShape] = (),
        *,
        camera: CameraView | Literal["auto"] | None = "auto",
        with_reference: bool = True,
    ) -> None:
        """Draw the robot, the obstacles and the reference point (replacing any scene).

        Args:
            model: The robot's ``pinocchio.Model``.
            visual_model: Its VISUAL ``pinocchio.GeometryModel``.
            obstacles: Obstacle shapes (an :class:`ObstacleTrack` works too: its positions
                are ignored here).
            camera: A camera view, ``"auto"`` to frame the scene at the first update (planar
                motion seen from above), or None to leave the camera alone.
            with_reference: Draw the reference point.
        """
        scene = _Scene(self.style)
        if self.style.force_scale is None:
            scene.force_scale = 0.01
        cmds = scene.load_commands(model, visual_model, obstacles, with_reference=with_reference)
        cmds.extend(scene.settings_commands(None))
        self._scene = scene
        self._visible = {}
        self._camera = camera
        self._framed = False
        self._pace = None
        self._last_tick = None
        if isinstance(camera, CameraView):
            cam_cmds, _ = _camera_commands(scene.prefix, camera, shift_root=True)
            cmds.extend(cam_cmds)
            self._framed = True
        self.send(cmds)
        if not self.quiet:
            print(f"vffnull live viewer: force arrows {format_force_scale(scene.force_scale)}")

    @property
    def force_scale(self) -> float:
        """Force arrows' length per newton [m/N]."""
        if self._scene is None:
            return self.style.force_scale or 0.01
        return self._scene.force_scale

    def update(
        self,
        q: ArrayLike,
        obstacle_positions: ArrayLike | None = None,
        reference: ArrayLike | None = None,
        overlays: OverlayFrame | None = None,
    ) -> None:
        """Move everything to one time step.

        Args:
            q: Robot configuration, shape (nq,).
            obstacle_positions: Obstacle centres in the order given to :meth:`load`,
                shape (n_obstacles, 3) [m], or None to leave them.
            reference: Reference point, shape (3,) [m], or None to leave it.
            overlays: The field's pairs at this step, or None to leave them.
        """
        if self._scene is None:
            raise ViewerError("call load() before update()")
        scene = self._scene
        cmds = scene.frame_commands(q, obstacle_positions, reference, overlays, self._visible)
        if not self._framed and self._camera == "auto":
            cmds.extend(_reach_commands(scene, q, obstacle_positions, reference))
            self._framed = True
        self.send(cmds)

    def due(self, t: float, rate: float = 30.0) -> bool:
        """Whether :meth:`tick` at simulated time ``t`` [s] would draw (at most ``rate`` [1/s])."""
        return self._last_tick is None or t >= self._last_tick + 1.0 / rate - 1e-12

    def tick(
        self,
        t: float,
        q: ArrayLike,
        obstacle_positions: ArrayLike | None = None,
        reference: ArrayLike | None = None,
        overlays: OverlayFrame | None = None,
        *,
        rate: float = 30.0,
        speed: float = 1.0,
    ) -> bool:
        """Throttled :meth:`update` for a running simulation, paced to scaled real time.

        Draws at most ``rate`` times per second of simulated time and, before drawing, sleeps
        until ``(t - t_first) / speed`` seconds have passed since the first tick (a simulation
        slower than that simply runs as fast as it can). Compute costly overlays only when
        :meth:`due` says so.

        Args:
            t: Simulated time [s].
            q: Robot configuration, shape (nq,).
            obstacle_positions: Obstacle centres, shape (n_obstacles, 3) [m], or None.
            reference: Reference point, shape (3,) [m], or None.
            overlays: The field's pairs at this step, or None.
            rate: Largest number of updates per second of simulated time [1/s].
            speed: Playback speed relative to real time [-]; ``math.inf`` never sleeps.

        Returns:
            True if the view was updated.
        """
        if not self.due(t, rate):
            return False
        now = time.monotonic()
        if self._pace is None or (self._last_tick is not None and t < self._last_tick):
            self._pace = (float(t), now)  # first tick, or time went backwards (a new run)
        t0, w0 = self._pace
        if speed > 0 and math.isfinite(speed):
            pause = w0 + (float(t) - t0) / speed - now
            if pause > 0:
                time.sleep(pause)
        self.update(q, obstacle_positions, reference, overlays)
        self._last_tick = float(t)
        return True

    def play(self, data: Any, *, speed: float = 1.0, rate: float = 30.0, loops: int = 1) -> None:
        """Play a recorded run in scaled real time (``load`` is done here).

        Args:
            data: A :class:`ReplayData` (or object with ``to_replay_data()``).
            speed: Playback speed relative to real time [-].
            rate: Updates per second of simulated time [1/s].
            loops: How many times to play it.
        """
        rd = _as_replay_data(data)
        self.load(rd.model, rd.visual_model, rd.obstacles, with_reference=rd.reference is not None)
        idx, _ = sample_frames(rd.t, rate)
        for _ in range(max(1, loops)):
            start = time.monotonic()
            for k in idx:
                due = start + (rd.t[k] - rd.t[0]) / speed
                pause = due - time.monotonic()
                if pause > 0:
                    time.sleep(pause)
                self.update(
                    rd.q[k],
                    np.array([o.positions[k] for o in rd.obstacles]).reshape(-1, 3),
                    None if rd.reference is None else rd.reference[k],
                    None if rd.overlays is None else rd.overlays.frame(int(k)),
                )
