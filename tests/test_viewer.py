"""The 3-D view without a browser: data checks, camera framing, replay pages, live server."""

from __future__ import annotations

import base64
import gzip
import math
import os
import re
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import psutil
import pytest
from browser import (
    panda_replay_data,
    planar_models,
    planar_replay_data,
    replay_info,
)

from vffnull.errors import StateError, VffnullError
from vffnull.viz.camera import bounding_box, detect_plane, frame_scene
from vffnull.viz.replay import replay_html, save_replay
from vffnull.viz.viewer import (
    LiveViewer,
    ObstacleShape,
    ObstacleTrack,
    OverlayFrame,
    Overlays,
    ReplayData,
    ViewerError,
    ViewerStyle,
    auto_force_scale,
    sample_frames,
    show,
)


def decode_commands(html_path: Path) -> list[dict]:
    """The meshcat commands a replay page embeds, decoded as the page does."""
    import umsgpack

    text = html_path.read_text(encoding="utf-8")
    info = replay_info(html_path)
    m = re.search(r'id="vff-data">([A-Za-z0-9+/=\s]*)</script>', text)
    assert m
    blob = base64.b64decode(m.group(1))
    if info["compressed"]:
        blob = gzip.decompress(blob)
    out, off = [], 0
    for n in info["lengths"]:
        out.append(umsgpack.unpackb(blob[off : off + n]))
        off += n
    assert off == len(blob)
    return out


@pytest.fixture(scope="module")
def planar(tmp_path_factory: pytest.TempPathFactory) -> ReplayData:
    return planar_replay_data(tmp_path_factory.mktemp("planar"), seconds=3.0)


# ------------------------------------------------------------------------------- data checks


def test_obstacle_shapes_are_checked() -> None:
    ObstacleShape("s", "sphere", 0.1, None, None)
    ObstacleShape("b", "box", None, None, (0.1, 0.2, 0.3))
    with pytest.raises(StateError, match="radius"):
        ObstacleShape("s", "sphere", None, None, None)
    with pytest.raises(StateError, match="length"):
        ObstacleShape("c", "cylinder", 0.1, None, None)
    with pytest.raises(StateError, match="size"):
        ObstacleShape("b", "box", None, None, (0.1, 0.0, 0.3))
    with pytest.raises(StateError, match="unknown shape"):
        ObstacleShape("x", "cone", 0.1, 0.1, None)  # type: ignore[arg-type]
    with pytest.raises(StateError, match="name"):
        ObstacleShape("a/b", "sphere", 0.1, None, None)
    with pytest.raises(StateError, match="shape"):
        ObstacleTrack("s", "sphere", 0.1, None, None, np.zeros((4, 2)))
    assert issubclass(StateError, VffnullError)
    cap = ObstacleShape("c", "capsule", 0.1, 0.4, None)
    np.testing.assert_allclose(cap.half_extent(), [0.1, 0.1, 0.3])


def test_replay_data_checks_lengths(tmp_path: Path) -> None:
    model, visual = planar_models(tmp_path)
    t = np.linspace(0, 1, 5)
    q = np.zeros((5, 4))
    ReplayData(model, visual, t, q)
    with pytest.raises(StateError, match="q must have shape"):
        ReplayData(model, visual, t, np.zeros((5, 3)))
    with pytest.raises(StateError, match="non-decreasing"):
        ReplayData(model, visual, t[::-1], q)
    with pytest.raises(StateError, match="positions"):
        ReplayData(
            model, visual, t, q, [ObstacleTrack("s", "sphere", 0.1, None, None, np.zeros((4, 3)))]
        )
    with pytest.raises(StateError, match="unique"):
        o = ObstacleTrack("s", "sphere", 0.1, None, None, np.zeros((5, 3)))
        ReplayData(model, visual, t, q, [o, o])
    with pytest.raises(StateError, match="reference"):
        ReplayData(model, visual, t, q, reference=np.zeros((5, 2)))
    with pytest.raises(StateError, match="non-finite"):
        ReplayData(model, visual, t, np.full((5, 4), np.nan))
    ov = Overlays(np.zeros((4, 2, 3)), np.zeros((4, 2, 3)), np.zeros((4, 2, 3)), np.zeros((4, 2)))
    with pytest.raises(StateError, match="overlays"):
        ReplayData(model, visual, t, q, overlays=ov)


def test_overlays_allow_nan_only_for_inactive_pairs() -> None:
    wl = np.full((3, 2, 3), np.nan)
    wl[:, 0] = 1.0
    act = np.array([[True, False]] * 3)
    ov = Overlays(wl, wl.copy(), np.zeros((3, 2, 3)), act, ("a", "b"))
    assert ov.n_pairs == 2
    fr = ov.frame(1)
    assert isinstance(fr, OverlayFrame) and fr.n_pairs == 2
    assert np.all(np.isfinite(fr.witness_link))
    act[0, 1] = True
    with pytest.raises(StateError, match="non-finite"):
        Overlays(wl, wl.copy(), np.zeros((3, 2, 3)), act)
    with pytest.raises(StateError, match="pair_names"):
        Overlays(wl, wl.copy(), np.zeros((3, 2, 3)), act & False, ("a",))


# ------------------------------------------------------------------------------------ camera


def test_detect_plane() -> None:
    rng = np.random.default_rng(1)
    xy = rng.uniform(-2, 2, (50, 2))
    flat = np.column_stack([xy, np.full(50, 0.3)])
    np.testing.assert_allclose(detect_plane(flat), [0, 0, 1])
    # A tilted plane through the origin: x + z = 0.
    tilted = np.column_stack([xy[:, 0], xy[:, 1], -xy[:, 0]])
    n = detect_plane(tilted)
    assert n is not None
    np.testing.assert_allclose(abs(n @ np.array([1, 0, 1]) / math.sqrt(2)), 1.0, atol=1e-9)
    assert detect_plane(rng.uniform(-1, 1, (50, 3))) is None
    np.testing.assert_allclose(detect_plane(np.zeros((1, 3))), [0, 0, 1])  # degenerate


def test_frame_scene_planar_is_a_top_view() -> None:
    lo, hi = np.array([0.0, -1.0, -0.05]), np.array([4.0, 3.0, 0.05])
    view = frame_scene(lo, hi, plane_normal=[0, 0, 1])
    assert view.planar
    np.testing.assert_allclose(view.target, [2.0, 1.0, 0.0])
    d = view.position - view.target
    assert d[2] > 5.0 and abs(d[0]) < 1e-9 and -1e-2 < d[1] < 0  # above, nudged to -y
    half = math.tan(math.radians(view.fov) / 2) * d[2]
    assert half >= 2.0  # the 4 m tall box (2 m each side of the target) fits vertically


def test_frame_scene_3d_contains_box() -> None:
    lo, hi = np.array([-0.3, -0.5, 0.0]), np.array([0.6, 0.6, 1.1])
    view = frame_scene(lo, hi, aspect=4 / 3)
    assert not view.planar and view.position[2] > view.target[2]
    f = view.target - view.position
    f /= np.linalg.norm(f)
    r = np.cross(f, [0, 0, 1])
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    tan = math.tan(math.radians(view.fov) / 2)
    for i in range(8):
        c = np.where([i & 4, i & 2, i & 1], hi, lo) - view.position
        z = c @ f
        assert z > view.near
        assert abs(c @ u) <= tan * z + 1e-9
        assert abs(c @ r) <= tan * 4 / 3 * z + 1e-9
    assert bounding_box(np.zeros((0, 3)))[0].shape == (3,)


# --------------------------------------------------------------------------------- pieces


def test_sample_frames() -> None:
    t = np.linspace(0.0, 1.0, 1001)
    idx, frames = sample_frames(t, 30.0)
    assert frames[0] == 0 and math.isclose(frames[-1], 30.0)
    assert len(frames) == 31
    np.testing.assert_allclose(t[idx], frames / 30.0, atol=1e-3)
    idx, frames = sample_frames(np.linspace(0, 0.95, 20), 10.0)
    assert math.isclose(frames[-1], 9.5) and idx[-1] == 19
    idx, frames = sample_frames(np.array([2.0]), 30.0)  # one sample still gives a clip
    assert list(idx) == [0, 0] and frames[-1] > 0
    with pytest.raises(StateError):
        sample_frames(t, 0.0)


def test_auto_force_scale_is_round() -> None:
    s = auto_force_scale(np.array([[0.0, 37.0, 0.0]]), 4.0)
    assert s in (0.01, 0.02, 0.05, 0.005, 0.002)
    assert 0.3 * 4.0 / 37.0 / 2.5 <= s <= 0.3 * 4.0 / 37.0
    assert auto_force_scale(np.zeros((0, 3)), 4.0) == 0.01


def test_capsule_obstacle_is_pinocchios_closed_mesh() -> None:
    """A capsule obstacle is Pinocchio's capsule mesh: radius and caps where they belong."""
    import umsgpack

    from vffnull.viz.viewer.objects import _obstacle_object
    from vffnull.viz.viewer.recorder import _Ids

    obj = _obstacle_object(_Ids(), ViewerStyle(), ObstacleShape("pill", "capsule", 0.1, 0.4, None))
    data = obj["geometries"][0]["data"]
    v = np.frombuffer(data["attributes"]["position"]["array"].data, dtype="<f4").reshape(-1, 3)
    f = np.frombuffer(data["index"]["array"].data, dtype="<u4")
    assert isinstance(data["index"]["array"], umsgpack.Ext)
    assert f.size % 3 == 0 and f.max() < len(v)
    assert np.all(np.linalg.norm(v[:, :2], axis=1) <= 0.1 + 1e-6)
    np.testing.assert_allclose([v[:, 2].min(), v[:, 2].max()], [-0.3, 0.3], atol=1e-6)
    assert obj["object"]["uuid"].startswith("vffnull-obj-")


# ------------------------------------------------------------------------------------ replay


def test_planar_replay_page(planar: ReplayData, tmp_path: Path) -> None:
    out = save_replay(tmp_path / "sub" / "replay.html", planar, fps=30)
    assert out.exists() and out.suffix == ".html"
    info = replay_info(out)
    assert info["planar"] is True
    assert math.isclose(info["duration"], 3.0)
    assert info["n_pairs_drawn"] >= 1
    assert "m/N" in info["force_scale_text"]
    text = out.read_text(encoding="utf-8")
    assert f"force arrows {info['force_scale']:g} m/N" in text  # in the page title
    cmds = decode_commands(out)
    kinds = [c["type"] for c in cmds]
    assert kinds.count("set_animation") == 1 and kinds[-1] == "set_animation"
    objects = {c["path"] for c in cmds if c["type"] == "set_object"}
    assert {f"/meshcat/vffnull/robot/link{i}_0" for i in range(1, 5)} <= objects
    assert "/meshcat/vffnull/obstacles/disk" in objects
    assert "/meshcat/vffnull/reference" in objects
    assert any(p.startswith("/meshcat/vffnull/field/link") for p in objects)
    # Robot colour from the URDF's material.
    link = next(c for c in cmds if c.get("path") == "/meshcat/vffnull/robot/link2_0")
    color = link["object"]["materials"][0]["color"]
    assert color == (255 << 16) + (round(0.55 * 255) << 8)
    anim = cmds[-1]
    assert anim["options"]["play"] is True and anim["options"]["repetitions"] == math.inf
    paths = {a["path"] for a in anim["animations"]}
    assert "/meshcat/vffnull/obstacles/disk" in paths
    for a in anim["animations"]:
        clip = a["clip"]
        assert clip["fps"] == 30
        for tr in clip["tracks"]:
            times = [k["time"] for k in tr["keys"]]
            assert times[0] == 0 and math.isclose(times[-1], 90.0, rel_tol=1e-6)
            assert times == sorted(times)
    disk = next(a for a in anim["animations"] if a["path"].endswith("/disk"))
    pos = disk["clip"]["tracks"][0]
    assert pos["name"] == ".position" and len(pos["keys"]) == 91
    np.testing.assert_allclose(
        pos["keys"][45]["value"], planar.obstacles[0].positions[150], atol=1e-5
    )
    # Overlay objects switch visibility with the pair's activity.
    vis = [
        tr
        for a in anim["animations"]
        if a["path"].endswith("/segment")
        for tr in a["clip"]["tracks"]
        if tr["name"] == ".visible"
    ]
    assert vis and all(tr["type"] == "boolean" for tr in vis)
    assert any(any(k["value"] for k in tr["keys"]) for tr in vis)


def test_replay_is_deterministic_and_self_contained(planar: ReplayData) -> None:
    a = replay_html(planar, fps=10)
    b = replay_html(planar, fps=10)
    assert a == b
    assert not re.search(r"<script[^>]+src\s*=", a, re.I)
    assert not re.search(r"<link[^>]+href\s*=\s*[\"']?https?:", a, re.I)
    assert not re.search(r"""(src|href)\s*=\s*["']?(https?:)?//""", a, re.I)
    assert "MeshCat" in a and "handle_command_bytearray" in a
    raw = replay_html(planar, fps=10, compress=False)
    assert len(raw) > len(a)


def test_planar_replay_size(tmp_path: Path) -> None:
    data = planar_replay_data(tmp_path, seconds=10.0)
    out = save_replay(tmp_path / "planar10.html", data)
    size = out.stat().st_size
    print(f"\n10 s planar replay: {size / 1e6:.2f} MB")
    assert size < 2.5e6


def test_panda_replay_sizes(tmp_path: Path) -> None:
    data = panda_replay_data(seconds=2.0)
    full = save_replay(tmp_path / "panda.html", data)
    compact = save_replay(
        tmp_path / "panda_compact.html", data, style=ViewerStyle(meshes="compact")
    )
    sf, sc = full.stat().st_size, compact.stat().st_size
    print(f"\n2 s Panda replay: {sf / 1e6:.2f} MB (Collada meshes), {sc / 1e6:.2f} MB (compact)")
    assert sc < sf < 12e6
    cmds = decode_commands(full)
    meshes = [c for c in cmds if c["type"] == "set_object" and "/robot/" in c["path"]]
    assert len(meshes) == len(data.visual_model.geometryObjects)
    assert meshes[0]["object"]["object"]["type"] == "_meshfile_object"  # own materials
    info = replay_info(full)
    assert info["planar"] is False
    assert info["camera_position"][2] > info["camera_target"][2]
    cc = decode_commands(compact)
    geo = next(c for c in cc if c["type"] == "set_object" and "/robot/" in c["path"])
    assert geo["object"]["geometries"][0]["type"] == "BufferGeometry"


def test_command_envelopes_are_meshcats_lowering() -> None:
    from vffnull.viz.viewer import _import_meshcat

    _import_meshcat()
    from meshcat.commands import SetProperty, SetTransform
    from meshcat.path import Path as MeshcatPath

    from vffnull.viz.viewer.commands import _set_property, _set_transform

    m = np.arange(16.0).reshape(4, 4)
    path = MeshcatPath(("meshcat", "vffnull", "robot"))
    assert _set_transform("/meshcat/vffnull/robot", m) == SetTransform(m, path).lower()
    assert _set_property("/meshcat/vffnull/robot", "visible", False) == (
        SetProperty("visible", False, path).lower()
    )


def test_robot_colour_over_collada_meshes_draws_coals_triangles(tmp_path: Path) -> None:
    data = panda_replay_data(seconds=0.2)
    out = save_replay(tmp_path / "blue.html", data, style=ViewerStyle(robot_color=(0, 0, 1, 1)))
    meshes = [
        c for c in decode_commands(out) if c["type"] == "set_object" and "/robot/" in c["path"]
    ]
    assert len(meshes) == len(data.visual_model.geometryObjects)
    for c in meshes:
        assert c["object"]["geometries"][0]["type"] == "BufferGeometry"
        assert c["object"]["materials"][0]["color"] == 0x0000FF


def test_building_a_replay_opens_no_socket(
    planar: ReplayData, monkeypatch: pytest.MonkeyPatch
) -> None:
    """meshcat's Visualizer records into a window of ours: no server, no ZMQ, no network."""

    def refuse(*args: object, **kwargs: object) -> None:
        raise AssertionError(f"a socket was opened: {args}")

    monkeypatch.setattr(socket, "socket", refuse)
    monkeypatch.setattr(subprocess, "Popen", refuse)
    assert "vff-info" in replay_html(planar, fps=5)


def test_a_static_base_below_the_plane_keeps_the_top_view(tmp_path: Path) -> None:
    import coal
    import pinocchio as pin

    data = planar_replay_data(tmp_path, seconds=1.0)
    visual = data.visual_model.copy()
    base = pin.GeometryObject(
        "base", 0, 0, pin.SE3(np.eye(3), np.array([0, 0, -0.05])), coal.Box(0.2, 0.2, 0.1)
    )
    base.meshColor = np.array([0.25, 0.25, 0.25, 1.0])
    visual.addGeometryObject(base)
    rd = ReplayData(data.model, visual, data.t, data.q, data.obstacles, data.reference)
    out = save_replay(tmp_path / "r.html", rd)
    assert replay_info(out)["planar"] is True


def test_replay_accepts_result_like_objects(planar: ReplayData) -> None:
    class Result:
        def to_replay_data(self) -> ReplayData:
            return planar

    assert "vff-info" in replay_html(Result(), fps=5)
    with pytest.raises(TypeError):
        replay_html(object())


# -------------------------------------------------------------------------------------- live


def _gone(pid: int, timeout: float = 10.0) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            if psutil.Process(pid).status() == psutil.STATUS_ZOMBIE:
                return True
        except psutil.NoSuchProcess:
            return True
        time.sleep(0.05)
    return False


def test_live_viewer_binds_loopback_and_stops(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    model, visual = planar_models(tmp_path)
    with LiveViewer() as lv:
        out = capsys.readouterr().out
        assert lv.url in out and lv.url.startswith("http://127.0.0.1:")
        pid = lv.process.pid if lv.process else -1
        listening = [
            c.laddr
            for c in psutil.Process(pid).net_connections(kind="inet")
            if c.status == "LISTEN"
        ]
        assert len(listening) == 2 and all(a.ip == "127.0.0.1" for a in listening)
        lv.load(model, visual, [ObstacleShape("disk", "cylinder", 0.25, 0.1, None)])
        frame = OverlayFrame(
            np.array([[1.0, 0.05, 0.0]]),
            np.array([[1.0, 0.5, 0.0]]),
            np.array([[0.0, -5.0, 0.0]]),
            np.array([True]),
        )
        for k in range(5):
            lv.update(np.full(4, 0.1 * k), [[2.0, 1.0, 0.0]], [3.0, 1.0, 0.0], frame)
        with pytest.raises(StateError):
            lv.update(np.zeros(3))
    assert not lv.running and _gone(pid)


def test_live_viewer_scans_past_busy_ports() -> None:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        busy = s.getsockname()[1]
        with LiveViewer(web_port=busy, zmq_port=busy, quiet=True) as lv:
            assert lv.url != f"http://127.0.0.1:{busy}/static/"
            assert not lv.zmq_url.endswith(f":{busy}")
            pid = lv.process.pid if lv.process else -1
    assert _gone(pid)


def test_live_viewer_stops_on_exception_and_needs_load() -> None:
    with pytest.raises(RuntimeError, match="boom"), LiveViewer(quiet=True) as lv:
        pid = lv.process.pid if lv.process else -1
        with pytest.raises(ViewerError, match="load"):
            lv.update(np.zeros(4))
        raise RuntimeError("boom")
    assert _gone(pid)
    with pytest.raises(ViewerError):
        lv.update(np.zeros(4))


@pytest.mark.parametrize("how", ["sigkill", "sigint"])
def test_live_server_dies_with_its_parent(how: str) -> None:
    code = (
        "import time\n"
        "from vffnull.viz.viewer import LiveViewer\n"
        "with LiveViewer(quiet=True) as lv:\n"
        "    print(lv.process.pid, flush=True)\n"
        "    time.sleep(60)\n"
    )
    env = dict(os.environ, PYTHONPATH=str(Path(__file__).resolve().parents[1] / "src"))
    proc = subprocess.Popen(
        [sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env
    )
    try:
        assert proc.stdout is not None
        server = int(proc.stdout.readline())
        assert psutil.pid_exists(server)
        proc.send_signal(signal.SIGKILL if how == "sigkill" else signal.SIGINT)
        proc.wait(timeout=20)
        assert _gone(server), f"meshcat server {server} outlived its parent ({how})"
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()


def test_show_sends_an_animation_to_a_live_viewer(planar: ReplayData) -> None:
    with LiveViewer(quiet=True) as lv:
        vis = show(planar, lv, fps=10)
        assert vis is lv.visualizer
        assert "<html" in vis.static_html().lower()  # the server holds the scene


def test_tick_throttles_and_paces(tmp_path: Path) -> None:
    model, visual = planar_models(tmp_path)
    with LiveViewer(quiet=True) as lv:
        lv.load(model, visual)
        drawn = []
        start = time.monotonic()
        for k in range(201):  # 0.2 s of simulated time at 1 kHz
            t = k * 1e-3
            if lv.due(t, rate=30.0):
                drawn.append(lv.tick(t, np.zeros(4), rate=30.0, speed=1.0))
            else:
                assert not lv.tick(t, np.zeros(4), rate=30.0)
        elapsed = time.monotonic() - start
    assert all(drawn) and 6 <= len(drawn) <= 8  # 30 Hz of 0.2 s
    assert elapsed >= 0.15  # paced to real time


def test_minimal_replay_single_sample(tmp_path: Path) -> None:
    model, visual = planar_models(tmp_path)
    rd = ReplayData(model, visual, np.array([0.0]), np.zeros((1, 4)))
    out = save_replay(tmp_path / "one.html", rd)
    info = replay_info(out)
    assert info["duration"] > 0 and info["n_pairs_drawn"] == 0
    kinds = [c["type"] for c in decode_commands(out)]
    assert "set_animation" in kinds
    assert not any(c.get("path") == "/meshcat/vffnull/reference" for c in decode_commands(out))


def test_every_obstacle_shape_is_drawn(tmp_path: Path) -> None:
    model, visual = planar_models(tmp_path)
    n = 3
    obs = [
        ObstacleTrack("ball", "sphere", 0.1, None, None, np.zeros((n, 3))),
        ObstacleTrack("disk", "cylinder", 0.2, 0.05, None, np.ones((n, 3))),
        ObstacleTrack("crate", "box", None, None, (0.1, 0.2, 0.3), np.full((n, 3), 2.0)),
        ObstacleTrack("pill", "capsule", 0.05, 0.3, None, np.full((n, 3), -1.0)),
    ]
    rd = ReplayData(model, visual, np.linspace(0, 1, n), np.zeros((n, 4)), obs)
    cmds = decode_commands(save_replay(tmp_path / "shapes.html", rd))
    types = {
        c["path"].rsplit("/", 1)[-1]: c["object"]["geometries"][0]["type"]
        for c in cmds
        if c["type"] == "set_object" and "/obstacles/" in c["path"]
    }
    assert types == {
        "ball": "SphereGeometry",
        "disk": "CylinderGeometry",
        "crate": "BoxGeometry",
        "pill": "BufferGeometry",
    }


def test_show_into_a_plain_meshcat_visualizer(planar: ReplayData) -> None:
    import meshcat

    with LiveViewer(quiet=True) as lv:
        vis = meshcat.Visualizer(zmq_url=lv.zmq_url)
        try:
            assert show(planar, vis["demo"], fps=5).path.lower() == "/meshcat/demo"
        finally:
            vis.window.zmq_socket.close(linger=0)


def test_each_obstacle_is_drawn_in_its_scenario_colour(tmp_path: Path) -> None:
    """``obstacles.color`` reaches the replay: the obstacle's material and its legend row; an
    obstacle without one keeps the style's colour."""
    import html

    from vffnull.app.replay_bridge import replay_data
    from vffnull.app.runner import build_run, simulate_run
    from vffnull.resources import shipped_scenarios_folder
    from vffnull.scenario import load_scenario

    path = shipped_scenarios_folder() / "paper_case1.toml"
    run = build_run(load_scenario(path, ["obstacles.0.color=[0.0, 0.0, 1.0]"]))
    result = simulate_run(run, duration=0.05)
    out = save_replay(tmp_path / "replay.html", replay_data(run, result.series), fps=30)
    disk = next(
        c for c in decode_commands(out) if c.get("path") == "/meshcat/vffnull/obstacles/disk"
    )
    assert disk["object"]["materials"][0]["color"] == 0x0000FF
    assert replay_info(out)["obstacle_colors"] == ["#0000ff"]
    page = html.unescape(out.read_text(encoding="utf-8"))
    assert 'style="background:#0000ff"></span>obstacle<' in page

    two = [
        ObstacleShape("a", "sphere", 0.1, None, None, (0.0, 1.0, 0.0)),
        ObstacleShape("b", "sphere", 0.1, None, None),
    ]
    from vffnull.viz.viewer.objects import _obstacle_object
    from vffnull.viz.viewer.recorder import _Ids

    colours = [_obstacle_object(_Ids(), ViewerStyle(), o)["materials"][0]["color"] for o in two]
    assert colours == [0x00FF00, (219 << 16) + (20 << 8) + 20]  # the style's (0.86, 0.08, 0.08)
    with pytest.raises(StateError, match=r"c\.color: each entry must be in \[0, 1\]"):
        ObstacleShape("c", "sphere", 0.1, None, None, (1.5, 0.0, 0.0))


def test_replay_of_a_robot_without_visual_geometry(tmp_path: Path) -> None:
    """A robot with nothing to draw (every visual mesh missing, no collision stand-in) still
    gets a replay framed on its obstacle and reference."""
    import pinocchio as pin

    from vffnull.model.robot import load_robot
    from vffnull.resources import shipped_robots_folder

    robot = load_robot(shipped_robots_folder() / "planar_4dof.urdf", "ee", "xy")
    n = 5
    q = np.linspace(0.0, 0.5, n)[:, None] * np.ones((1, robot.nq))
    disk = ObstacleTrack("disk", "sphere", 0.1, None, None, np.tile([1.5, 1.0, 0.0], (n, 1)))
    data = ReplayData(robot.model, pin.GeometryModel(), np.linspace(0, 1, n), q, [disk])
    out = save_replay(tmp_path / "replay.html", data, fps=10)
    info = replay_info(out)
    assert math.isclose(info["duration"], 1.0) and len(info["camera_target"]) == 3
    paths = {c["path"] for c in decode_commands(out) if c["type"] == "set_object"}
    assert "/meshcat/vffnull/obstacles/disk" in paths
    assert not any(p.startswith("/meshcat/vffnull/robot/") for p in paths)


def test_a_run_that_did_not_end_well_says_so_in_its_replay(tmp_path: Path) -> None:
    """The legend shows how a run ended that did not reach its duration (escaped, shortened),
    and a run of milliseconds gets the digits to tell its samples apart."""
    from vffnull.app.replay_bridge import run_ending

    model, visual = planar_models(tmp_path)
    t = np.array([0.0, 0.001, 0.002, 0.003])
    ending = run_ending(
        {"status": "diverged", "simulated_s": 0.004, "error": "t = 0.0040 s: <q> not finite"}
    )
    assert ending == "diverged at t = 0.0040 s: <q> not finite"
    page = replay_html(ReplayData(model, visual, t, np.zeros((4, 4)), ending=ending))
    assert '<div class="ending">diverged at t = 0.0040 s: &lt;q&gt; not finite</div>' in page
    assert re.search(r'"time_digits":\s*4', page)
    long = replay_html(ReplayData(model, visual, t, np.zeros((4, 4)), ending="x" * 1000))
    assert '<div class="ending">' + "x" * 237 + "...</div>" in long
    plain = replay_html(ReplayData(model, visual, 10 * t, np.zeros((4, 4))))
    assert 'class="ending"' not in plain and re.search(r'"time_digits":\s*3', plain)
    assert run_ending({"status": "ok", "error": None}) == ""
    stopped = {"status": "interrupted", "simulated_s": 3.25, "error": "interrupted at t = 3.25 s"}
    assert run_ending(stopped) == "interrupted at t = 3.25 s"
    assert run_ending({**stopped, "error": None}) == "interrupted at t = 3.25 s"
