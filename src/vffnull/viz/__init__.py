"""vffnull.viz: what a run looks like, read from its logged data (the last stage of the data flow).

Nothing here computes control: every function takes the data of a run (a
:class:`ReplayData`, or the time series of ``timeseries.npz``) and draws it.

* :mod:`vffnull.viz.viewer`: the 3-D scene in meshcat (:class:`ReplayData` and its parts,
  :func:`show` in a notebook, :class:`LiveViewer` while a run is simulated, on a loopback-only
  server);
* :mod:`vffnull.viz.replay`: the self-contained ``replay.html`` (:func:`save_replay`,
  :func:`replay_html`: no server, no network);
* :mod:`vffnull.viz.plots`: the PNG figures in the paper's style (:func:`save_figures`);
* :mod:`vffnull.viz.camera`: where the camera stands for a scene (:func:`frame_scene`).

meshcat and matplotlib are imported only when a function needs them.
"""

from vffnull.viz.camera import CameraView, bounding_box, detect_plane, frame_scene
from vffnull.viz.plots import save_figures
from vffnull.viz.replay import meshcat_js, pack_commands, replay_html, save_replay
from vffnull.viz.viewer import (
    LiveViewer,
    ObstacleShape,
    ObstacleTrack,
    OverlayFrame,
    Overlays,
    ReplayData,
    ViewerError,
    ViewerStyle,
    show,
)

__all__ = [
    "CameraView",
    "LiveViewer",
    "ObstacleShape",
    "ObstacleTrack",
    "OverlayFrame",
    "Overlays",
    "ReplayData",
    "ViewerError",
    "ViewerStyle",
    "bounding_box",
    "detect_plane",
    "frame_scene",
    "meshcat_js",
    "pack_commands",
    "replay_html",
    "save_figures",
    "save_replay",
    "show",
]
