"""The meshcat server subprocess: bound to 127.0.0.1, started, read, and stopped with its group.

Kept rather than ``meshcat.Visualizer()``'s own server: that one (``meshcat-server``) listens
on every interface, is never stopped with its parent, and prints its URL on our output. This
one runs meshcat's own ``ZMQWebSocketBridge`` with its web server bound to the loopback address.
"""

from __future__ import annotations

import contextlib
import io
import os
import selectors
import signal
import subprocess
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import IO, Any

from vffnull.viz.viewer.commands import ViewerError, _import_meshcat

__all__: list[str] = []


_SERVER_CODE = "from vffnull.viz.viewer import _serve_main; _serve_main()"


def _serve_main(argv: Sequence[str] | None = None) -> None:
    """Entry point of the meshcat server subprocess, bound to 127.0.0.1 only.

    meshcat's own ``meshcat-server`` binds its web server on every interface; this one wraps
    the same ZMQ/websocket bridge but listens on the loopback address, scans for free ports
    from the given ones, prints ``zmq_url=`` and ``web_url=`` lines, and exits when its parent
    process dies.
    """
    import argparse

    parser = argparse.ArgumentParser(prog="vffnull-meshcat-server")
    parser.add_argument("--zmq-port", type=int, default=6000)
    parser.add_argument("--web-port", type=int, default=7000)
    parser.add_argument("--parent-pid", type=int, default=0)
    args = parser.parse_args(argv)

    import tornado.ioloop

    _import_meshcat()
    from meshcat.servers import zmqserver

    zmqserver.DEFAULT_ZMQ_PORT = args.zmq_port
    zmqserver.DEFAULT_FILESERVER_PORT = args.web_port

    class _LoopbackBridge(zmqserver.ZMQWebSocketBridge):
        def make_app(self) -> Any:
            app = super().make_app()
            listen = app.listen

            def listen_loopback(port: int, **kwargs: Any) -> Any:
                kwargs.setdefault("address", "127.0.0.1")
                return listen(port, **kwargs)

            app.listen = listen_loopback
            return app

    bridge = _LoopbackBridge(host="127.0.0.1")
    sys.stdout.write(f"zmq_url={bridge.zmq_url}\nweb_url={bridge.web_url}\n")
    sys.stdout.flush()
    # Nothing else goes to the pipe our parent reads (it stops reading after the URLs).
    os.dup2(2, 1)
    sys.stdout = sys.stderr

    parent = args.parent_pid

    def check_parent() -> None:
        if parent and os.getppid() != parent:
            tornado.ioloop.IOLoop.current().stop()

    tornado.ioloop.PeriodicCallback(check_parent, 500).start()
    with contextlib.suppress(KeyboardInterrupt):
        bridge.run()


def _spawn_server(zmq_port: int, web_port: int, log: IO[bytes]) -> subprocess.Popen[bytes]:
    """Start the server subprocess (:func:`_serve_main`) in a session of its own.

    Args:
        zmq_port: First port tried for the ZMQ command socket.
        web_port: First port tried for the web page.
        log: Where the server's standard error (and, after the URLs, its output) goes.

    Returns:
        The process; its standard output is a pipe that first gives the URLs.
    """
    env = dict(os.environ)
    src = str(Path(__file__).resolve().parents[2])
    env["PYTHONPATH"] = src + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    cmd = [
        sys.executable,
        "-u",
        "-c",
        _SERVER_CODE,
        "--zmq-port",
        str(zmq_port),
        "--web-port",
        str(web_port),
        "--parent-pid",
        str(os.getpid()),
    ]
    return subprocess.Popen(
        cmd,
        stdin=subprocess.DEVNULL,
        stdout=subprocess.PIPE,
        stderr=log,
        env=env,
        start_new_session=True,
    )


def _read_urls(
    process: subprocess.Popen[bytes], timeout: float, log: IO[bytes] | None
) -> dict[str, str]:
    """The ``zmq_url`` and ``web_url`` the server prints, read within ``timeout`` [s].

    Closes the process's output pipe once both are read; raises :class:`ViewerError` (with
    the tail of ``log``) if the server exits or takes too long first.
    """
    assert process.stdout is not None
    out: dict[str, str] = {}
    buf = b""
    deadline = time.monotonic() + timeout
    with selectors.DefaultSelector() as sel:
        sel.register(process.stdout, selectors.EVENT_READ)
        while len(out) < 2:
            left = deadline - time.monotonic()
            if left <= 0:
                raise ViewerError(f"meshcat server did not start in time{_log_tail(log)}")
            if not sel.select(timeout=min(left, 0.2)):
                if process.poll() is not None:
                    break
                continue
            chunk = os.read(process.stdout.fileno(), 4096)
            if not chunk:
                break
            buf += chunk
            while b"\n" in buf:
                line, buf = buf.split(b"\n", 1)
                key, _, value = line.decode("utf-8", "replace").strip().partition("=")
                if key in ("zmq_url", "web_url"):
                    out[key] = value
    if len(out) < 2:
        code = process.poll()
        raise ViewerError(f"meshcat server exited early (code {code}){_log_tail(log)}")
    process.stdout.close()
    return out


def _log_tail(log: IO[bytes] | None) -> str:
    """The end of the server's log, as a suffix for an error message ("" if empty)."""
    if log is None:
        return ""
    try:
        log.seek(0)
        text = log.read().decode("utf-8", "replace")[-2000:]
    except (OSError, ValueError):
        return ""
    return f":\n{text}" if text.strip() else ""


def _connect(zmq_url: str, reply_timeout: float) -> Any:
    """A ``meshcat.Visualizer`` on the server; a command times out after ``reply_timeout`` [s]."""
    import zmq

    Visualizer = _import_meshcat().Visualizer

    with contextlib.redirect_stdout(io.StringIO()):
        vis = Visualizer(zmq_url=zmq_url)
    sock = vis.window.zmq_socket
    sock.setsockopt(zmq.LINGER, 0)
    sock.setsockopt(zmq.RCVTIMEO, int(reply_timeout * 1000))
    sock.setsockopt(zmq.SNDTIMEO, int(reply_timeout * 1000))
    return vis


def _kill_group(proc: subprocess.Popen[bytes]) -> None:
    """Stop a process started with ``start_new_session=True`` and everything in its group."""
    try:
        pgid = os.getpgid(proc.pid)
    except ProcessLookupError:
        pgid = None
    for sig, wait in ((signal.SIGTERM, 3.0), (signal.SIGKILL, 3.0)):
        try:
            if pgid is not None:
                os.killpg(pgid, sig)
            else:
                proc.send_signal(sig)
        except (ProcessLookupError, PermissionError):
            pass
        try:
            proc.wait(timeout=wait)
            break
        except subprocess.TimeoutExpired:
            continue
    if pgid is not None:
        # Reap stragglers of the group, if any survived SIGTERM of the leader.
        with contextlib.suppress(ProcessLookupError, PermissionError):
            os.killpg(pgid, signal.SIGKILL)
