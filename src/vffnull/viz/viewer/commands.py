"""Low-level meshcat commands: plain dicts, lowered as ``meshcat.commands`` would, and sinks.

The objects inside ``set_object`` come from meshcat and Pinocchio (:mod:`.recorder`); the
envelopes here (``set_object``, ``set_transform``, ``set_property``) are meshcat's lowering
written out, one line each (tests/test_viewer.py checks them equal to ``SetTransform`` and
``SetProperty``), because they wrap objects already lowered and run once per node and frame
in the live viewer. The live viewer's sink hands them to meshcat's own ``ViewerWindow``.

Nothing is imported from meshcat (slow: it pulls in zmq, tornado, IPython and PIL) before
:func:`_import_meshcat` is called.
"""

from __future__ import annotations

import warnings
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from vffnull.errors import VffnullError

__all__ = ["ViewerError"]


class ViewerError(VffnullError):
    """The viewer could not start, talk to its server, or draw a geometry."""


class _Sink(Protocol):
    def send(self, cmd: dict[str, Any]) -> None: ...


class _Lowered:
    """Adapter: an already lowered command, for ``meshcat``'s ``ViewerWindow.send``."""

    __slots__ = ("cmd",)

    def __init__(self, cmd: dict[str, Any]) -> None:
        self.cmd = cmd

    def lower(self) -> dict[str, Any]:
        return self.cmd


class _RecordingSink:
    """Keeps the commands (for a static page)."""

    def __init__(self) -> None:
        self.commands: list[dict[str, Any]] = []

    def send(self, cmd: dict[str, Any]) -> None:
        self.commands.append(cmd)


class _WindowSink:
    """Sends the commands to a meshcat server through a ``ViewerWindow``."""

    def __init__(self, window: Any) -> None:
        self.window = window

    def send(self, cmd: dict[str, Any]) -> None:
        try:
            self.window.send(_Lowered(cmd))
        except Exception as exc:  # zmq.Again on timeout, ZMQError on a dead server
            raise ViewerError(f"meshcat server did not answer: {exc!r}") from exc


def _import_meshcat() -> Any:
    """Import meshcat (slow; its server module warns about a pyzmq deprecation)."""
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", category=DeprecationWarning, module=r"meshcat(\..*)?")
        warnings.filterwarnings("ignore", message=r".*zmq\.eventloop\.ioloop.*")
        import meshcat
        import meshcat.animation
        import meshcat.path
    return meshcat


def _set_object(path: str, obj: dict[str, Any]) -> dict[str, Any]:
    return {"type": "set_object", "path": path, "object": obj}


def _set_transform(path: str, matrix: NDArray[np.float64]) -> dict[str, Any]:
    return {"type": "set_transform", "path": path, "matrix": _col_major(matrix)}


def _set_property(path: str, key: str, value: Any) -> dict[str, Any]:
    return {"type": "set_property", "path": path, "property": key, "value": value}


def _col_major(m: NDArray[np.float64]) -> list[float]:
    return [float(v) for v in np.asarray(m, dtype=float).T.reshape(-1)]
