"""3-D view of a run: the robot, the moving obstacles, the tip's reference and the field.

The simulation fills a :class:`ReplayData` (robot model and visual geometry, the configurations
over time, :class:`ObstacleTrack` s, the reference, and the :class:`Overlays` of the virtual
force field: for each link-obstacle pair within range, the two witness points and the force).
That data can be

* written to a self-contained HTML page that plays the run (:func:`save_replay`, in
  :mod:`vffnull.viz.replay`),
* shown in a meshcat viewer, e.g. from a notebook (:func:`show`),
* or streamed step by step while the simulation runs (:class:`LiveViewer`).

The scene lives under ``/meshcat/vffnull`` in meshcat's tree: ``robot/<geometry>``,
``obstacles/<name>``, ``reference`` and ``field/<pair>/{segment,shaft,head}``. Witness
segments are drawn as thin cylinders between the witness points, forces as arrows starting
at the link's witness point, ``ViewerStyle.force_scale`` metres long per newton.

The objects and commands come from the libraries: Pinocchio's ``MeshcatVisualizer`` loads the
robot's visual geometry (primitives, Collada, STL, OBJ, URDF colours) and meshcat's geometry,
command and animation classes build the rest, all recorded through a ``meshcat.Visualizer``
whose window is a recorder (no server, no network; :mod:`.recorder`). What no library does is
kept here: the self-contained page (:mod:`vffnull.viz.replay`), the loopback-only server
(:mod:`.server`), the witness-segment and force overlays (:mod:`.poses`, :mod:`.scene`), the
camera framing (:mod:`.framing`, :mod:`vffnull.viz.camera`) and the grid sized to the scene.

Nothing is imported from meshcat (slow: it pulls in zmq, tornado, IPython and PIL) before
it is needed.

Modules: :mod:`.data` (what a replay holds), :mod:`.overlays` (the field's pairs in it),
:mod:`.style` (colours, sizes, force scale), :mod:`.commands` (meshcat command dicts and where
they go), :mod:`.recorder` (the recording window, the robot through Pinocchio, deterministic
uuids), :mod:`.geometry` (meshcat primitives), :mod:`.objects` (the obstacles), :mod:`.poses`
(the field's segments and arrows), :mod:`.grid`, :mod:`.scene` (the scene tree and one time
step's commands), :mod:`.framing` (the camera), :mod:`.animation` (a run as one meshcat
animation), :mod:`.replay_scene` (all the commands of a replay), :mod:`.live` (the
:class:`LiveViewer`), :mod:`.server` (its loopback-only meshcat server subprocess) and
:mod:`.show`.
"""

from vffnull.viz.viewer.animation import sample_frames
from vffnull.viz.viewer.commands import ViewerError
from vffnull.viz.viewer.commands import _import_meshcat as _import_meshcat
from vffnull.viz.viewer.data import (
    ObstacleShape,
    ObstacleTrack,
    OverlayFrame,
    Overlays,
    ReplayData,
    ShapeKind,
)
from vffnull.viz.viewer.data import _as_replay_data as _as_replay_data
from vffnull.viz.viewer.live import LiveViewer
from vffnull.viz.viewer.replay_scene import _replay_scene as _replay_scene
from vffnull.viz.viewer.scene import ROOT_PATH
from vffnull.viz.viewer.server import _serve_main as _serve_main
from vffnull.viz.viewer.show import save_replay, show
from vffnull.viz.viewer.style import RGBA, ViewerStyle, auto_force_scale, format_force_scale

__all__ = [
    "RGBA",
    "ROOT_PATH",
    "LiveViewer",
    "ObstacleShape",
    "ObstacleTrack",
    "OverlayFrame",
    "Overlays",
    "ReplayData",
    "ShapeKind",
    "ViewerError",
    "ViewerStyle",
    "auto_force_scale",
    "format_force_scale",
    "sample_frames",
    "save_replay",
    "show",
]
