"""Self-contained HTML replays of a run (no server, no network: opens from ``file://``).

Kept rather than meshcat's ``Visualizer.static_html()``: that asks a running meshcat server
for its scene over ZMQ (no page without a server), holds only the scene as it stands (no
animation), and loads nothing until every command is in. The commands themselves are meshcat's
and Pinocchio's (:mod:`vffnull.viz.viewer.recorder`); this module only packs them.

:func:`save_replay` records the meshcat commands that build the scene and its animation
(``set_object``, ``set_transform``, ``set_property``, ``set_animation``) without any server,
packs each with msgpack as meshcat's server does, gzips the lot and embeds it as base64 in a
page that also inlines meshcat's bundled viewer (``main.min.js``). On load the page decodes
the commands and hands them to ``MeshCat.Viewer.handle_command_bytearray`` in order.

The animation autoplays and loops. The page reads parameters from its URL's fragment or
query string:

* ``t=<seconds>``: seek to that simulation time and pause there (deterministic, for
  screenshots), e.g. ``replay.html#t=2.5``;
* ``play=1``: keep playing after the seek;
* ``legend=0``: hide the legend overlay.

Changing the fragment (``location.hash``) seeks again. The page also exposes
``window.vffnull.seek(t)``, ``.play()``, ``.pause()`` and ``.time()``, and reports its state
(``loading``, ``ready``, ``error: ...``) in the element ``#vff-status`` and the
``data-vff-status`` attribute of ``<body>``.

No text of the run can end or comment out the page's blocks: the inlined JSON block has every
``<``, ``>`` and ``&`` written as a ``\\u`` escape (so a scenario description or an obstacle name
holding ``<!--<script>`` stays data), the scripts have ``</script`` and ``<!--`` (in any case)
escaped (:func:`script_safe_json`, :func:`script_safe_js`), and the visible texts are
HTML-escaped.
"""

from __future__ import annotations

import base64
import gzip
import html
import json
import os
import re
from pathlib import Path
from typing import Any

from vffnull.viz.files import write_atomic
from vffnull.viz.viewer.commands import _import_meshcat
from vffnull.viz.viewer.data import ReplayData, _as_replay_data
from vffnull.viz.viewer.replay_scene import _replay_scene
from vffnull.viz.viewer.style import ViewerStyle

__all__ = [
    "meshcat_js",
    "pack_commands",
    "replay_html",
    "save_replay",
    "script_safe_js",
    "script_safe_json",
]

_JSON_UNSAFE = {"<": "\\u003c", ">": "\\u003e", "&": "\\u0026"}
_JS_CLOSE = re.compile(r"</(script)", re.IGNORECASE)
_JS_COMMENT = re.compile(r"<!--")


def script_safe_json(value: Any) -> str:
    """JSON text that can sit inside a ``<script>`` element whatever strings it holds.

    ``<``, ``>`` and ``&`` can only occur inside JSON strings, where ``\\u003c``, ``\\u003e`` and
    ``\\u0026`` mean the same characters: the text cannot hold ``</script``, ``<!--`` or
    ``<script`` any more, and parses to the same value.
    """
    text = json.dumps(value, separators=(",", ":"), allow_nan=False)
    return re.sub(r"[<>&]", lambda m: _JSON_UNSAFE[m.group(0)], text)


def script_safe_js(js: str) -> str:
    """JavaScript source that can sit inside a ``<script>`` element.

    ``</script`` (any case) becomes ``<\\/script`` and ``<!--`` becomes ``\\x3C!--``: the same
    characters inside string and regular-expression literals (where a bundle holds them), and
    neither can end the element or switch the HTML parser into its escaped states.
    """
    return _JS_COMMENT.sub(r"\\x3C!--", _JS_CLOSE.sub(r"<\\/\1", js))


def meshcat_js() -> str:
    """The source of meshcat's bundled browser viewer (``viewer/dist/main.min.js``)."""
    meshcat = _import_meshcat()
    path = Path(meshcat.__file__).resolve().parent / "viewer" / "dist" / "main.min.js"
    return path.read_text(encoding="utf-8")


def pack_commands(commands: list[dict[str, Any]]) -> tuple[bytes, list[int]]:
    """Msgpack-encode lowered meshcat commands, one after the other.

    Floats are packed in single precision (as three.js uses them).

    Args:
        commands: Lowered commands (dicts with ``type`` and ``path``).

    Returns:
        The concatenated encodings and the byte length of each.
    """
    import umsgpack

    parts = [umsgpack.packb(c, force_float_precision="single") for c in commands]
    return b"".join(parts), [len(p) for p in parts]


def replay_html(
    data: ReplayData | Any,
    *,
    fps: float = 30.0,
    style: ViewerStyle | None = None,
    loop: bool = True,
    compress: bool = True,
) -> str:
    """The replay page as a string (see :func:`save_replay`)."""
    rd = _as_replay_data(data)
    st = style or ViewerStyle()
    _, cmds, info = _replay_scene(rd, st, fps, loop=loop)
    blob, lengths = pack_commands(cmds)
    if compress:
        blob = gzip.compress(blob, compresslevel=6, mtime=0)
    info = dict(info, lengths=lengths, compressed=bool(compress), loop=bool(loop))
    return _page(info, base64.b64encode(blob).decode("ascii"), meshcat_js(), st)


def save_replay(
    path: str | os.PathLike[str],
    data: ReplayData | Any,
    *,
    fps: float = 30.0,
    style: ViewerStyle | None = None,
    loop: bool = True,
    compress: bool = True,
) -> Path:
    """Write a self-contained HTML page that plays the run in meshcat's viewer.

    Args:
        path: Output file (``.html``); parent folders are created. Written atomically (a
            temporary file in the same folder, then renamed; see :mod:`vffnull.viz.files`).
        data: A :class:`~vffnull.viz.viewer.ReplayData` (or an object with ``to_replay_data()``).
        fps: Frame rate the run is subsampled to [1/s].
        style: Colours and sizes (force scale: ``style.force_scale`` m/N, or chosen from the
            largest force); None for the defaults.
        loop: Loop forever (else play once; meshcat then rewinds to the start).
        compress: Gzip the embedded scene (needs a browser with ``DecompressionStream``:
            Chromium 80+, Firefox 113+, Safari 16.4+); False embeds it raw (larger).

    Returns:
        The path written.
    """
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    text = replay_html(data, fps=fps, style=style, loop=loop, compress=compress)
    write_atomic(out, text)
    return out


def _legend_rows(info: dict[str, Any], st: ViewerStyle) -> str:
    colors = info["colors"]
    rows = []

    def row(color: str | None, label: str) -> None:
        sw = (
            f'<span class="sw" style="background:{color}"></span>'
            if color
            else '<span class="sw sw-none"></span>'
        )
        rows.append(f"<div>{sw}{html.escape(label)}</div>")

    row(colors["robot"], "robot" if colors["robot"] else "robot (mesh colours)")
    names, shades = info["obstacles"], info["obstacle_colors"]
    if len(set(shades)) == 1:  # one colour: one row
        row(shades[0], "obstacle" + ("s" if len(names) > 1 else ""))
    else:
        for name, shade in zip(names, shades, strict=True):
            row(shade, f"obstacle {name}")
    row(colors["reference"], "tip reference")
    if info["n_pairs_drawn"]:
        row(colors["segment"], "closest points (link - obstacle)")
        row(colors["force"], "field force on the link")
    return "\n".join(rows)


#: the longest ending text shown (the rest is in the run's summary.json)
_ENDING_MAX = 240


def _ending_row(info: dict[str, Any]) -> str:
    """The legend's row of how a run ended that did not reach its duration ("" if it did)."""
    ending = str(info.get("ending") or "")
    if not ending:
        return ""
    if len(ending) > _ENDING_MAX:
        ending = ending[: _ENDING_MAX - 3] + "..."
    return f'<div class="ending">{html.escape(ending)}</div>\n'


def _page(info: dict[str, Any], payload_b64: str, js: str, st: ViewerStyle) -> str:
    title = "vffnull replay" + (f" - {info['title']}" if info["title"] else "")
    full_title = f"{title} - force arrows {info['force_scale']:g} m/N"
    info_json = script_safe_json(info)
    js = script_safe_js(js)
    return f"""<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>{html.escape(full_title)}</title>
<style>
html, body {{ margin: 0; height: 100%; overflow: hidden; }}
#meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}
#vff-legend {{
  position: absolute; left: 8px; top: 8px; z-index: 10; pointer-events: none;
  font: 13px/1.35 system-ui, -apple-system, "DejaVu Sans", sans-serif; color: #111;
  background: rgba(255, 255, 255, 0.82); border-radius: 6px; padding: 6px 9px;
  box-shadow: 0 1px 3px rgba(0, 0, 0, 0.25); max-width: 46vw;
}}
#vff-legend .title {{ font-weight: 600; margin-bottom: 2px; }}
#vff-legend .sw {{
  display: inline-block; width: 11px; height: 11px; margin-right: 6px;
  vertical-align: -1px; border: 1px solid rgba(0, 0, 0, 0.35); border-radius: 2px;
}}
#vff-legend .sw-none {{ background: linear-gradient(135deg, #fff 45%, #888 55%); }}
#vff-status {{ color: #555; font-size: 11px; }}
#vff-legend .ending {{ color: #b00020; font-weight: 600; font-size: 12px; }}
#vff-legend.hidden {{ display: none; }}
</style>
</head>
<body data-vff-status="loading">
<div id="meshcat-pane"></div>
<div id="vff-legend">
<div class="title">{html.escape(title)}</div>
{_ending_row(info)}<div id="vff-time">t = 0.00 s</div>
<div>force arrows: {html.escape(info["force_scale_text"])}</div>
{_legend_rows(info, st)}
<div id="vff-status">loading</div>
</div>
<script type="application/json" id="vff-info">{info_json}</script>
<script type="application/octet-stream" id="vff-data">{payload_b64}</script>
<script>
{js}
</script>
<script>
{script_safe_js(_PAGE_JS)}
</script>
</body>
</html>
"""


_PAGE_JS = r"""
(function () {
  "use strict";
  var info = JSON.parse(document.getElementById("vff-info").textContent);
  var statusEl = document.getElementById("vff-status");
  var timeEl = document.getElementById("vff-time");
  function setStatus(s) {
    statusEl.textContent = s;
    document.body.setAttribute("data-vff-status", s);
  }
  window.addEventListener("error", function (e) { setStatus("error: " + e.message); });
  var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
  window.viewer = viewer;
  var seekTime = null;

  function bytesOf(b64) {
    var bin = atob(b64), n = bin.length, out = new Uint8Array(n);
    for (var i = 0; i < n; i++) { out[i] = bin.charCodeAt(i); }
    return out;
  }
  function payload() {
    var raw = bytesOf(document.getElementById("vff-data").textContent.trim());
    if (!info.compressed) { return Promise.resolve(raw); }
    if (typeof DecompressionStream === "undefined") {
      return Promise.reject(new Error("this browser cannot decompress the replay"));
    }
    var stream = new Blob([raw]).stream().pipeThrough(new DecompressionStream("gzip"));
    return new Response(stream).arrayBuffer().then(function (b) { return new Uint8Array(b); });
  }
  function params() {
    var p = new URLSearchParams(location.search.slice(1));
    new URLSearchParams(location.hash.slice(1)).forEach(function (v, k) { p.set(k, v); });
    return p;
  }
  function animTime() {
    var a = viewer.animator;
    if (!a || !a.actions.length) { return 0; }
    return a.actions.reduce(function (m, x) { return Math.max(m, x.time); }, 0);
  }
  function simTime() { return info.t0 + (seekTime !== null ? seekTime : animTime()); }
  function seek(t) {
    var a = viewer.animator;
    var x = Number(t);
    if (!isFinite(x)) { x = info.t0; }  // (a time that is not a number: the start)
    var rel = Math.max(0, Math.min(info.duration, x - info.t0));
    a.pause();
    a.seek(rel);
    a.display_progress(rel);
    seekTime = rel;
    viewer.set_dirty();
    showTime();
    return rel;
  }
  function play() { seekTime = null; viewer.animator.play(); }
  function pause() { seekTime = animTime(); viewer.animator.pause(); }
  function showTime() {
    var digits = info.time_digits || 2;
    timeEl.textContent = "t = " + simTime().toFixed(digits) + " s / " +
      (info.t0 + info.duration).toFixed(digits) + " s" + (seekTime !== null ? " (paused)" : "");
  }
  function applyParams() {
    var p = params();
    if (p.get("legend") === "0") {
      document.getElementById("vff-legend").classList.add("hidden");
    }
    if (p.has("t")) {
      seek(parseFloat(p.get("t")));
      if (p.get("play") === "1") { play(); }
    }
  }
  window.vffnull = {
    info: info, seek: seek, play: play, pause: pause, time: simTime, ready: false
  };
  function aimCamera() {
    // meshcat's orbit controls look at the origin: aim them at the scene's centre
    // (three.js is y-up: meshcat's (x, y, z) is three.js's (x, z, -y)).
    var c = info.camera_target;
    viewer.controls.target.set(c[0], c[2], -c[1]);
    viewer.controls.update();
    viewer.set_dirty();
  }
  payload().then(function (bytes) {
    var off = 0;
    info.lengths.forEach(function (len) {
      viewer.handle_command_bytearray(bytes.slice(off, off + len));
      off += len;
    });
    aimCamera();
    applyParams();
    window.addEventListener("hashchange", applyParams);
    window.vffnull.ready = true;
    setStatus("ready");
    (function tick() { showTime(); requestAnimationFrame(tick); })();
  }).catch(function (e) { setStatus("error: " + e); });
})();
"""
