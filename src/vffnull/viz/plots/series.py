"""The validated arrays of a run that the figures need (:class:`_Series`)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import NDArray

from vffnull.errors import VffnullError

__all__ = ["_Series"]


class _Series:
    """The validated arrays of a run that the figures need."""

    def __init__(self, series: Mapping[str, Any], task_axes: str) -> None:
        t = _get(series, "t", "(T,)")
        if t.ndim != 1 or t.shape[0] < 1:
            raise VffnullError(f"series['t'] has shape {t.shape}; expected shape (T,) with T >= 1")
        n_t = int(t.shape[0])
        self.t: NDArray[np.float64] = t.astype(float)

        self.x = _get_2d(series, "x", "(T, m)", n_t)
        m = int(self.x.shape[1])
        self.x_ref = _get_2d(series, "x_ref", "(T, m)", n_t, m)
        self.joint_angles = _get_2d(series, "joint_angles", "(T, n)", n_t)
        n = int(self.joint_angles.shape[1])
        self.tau_e = _get_2d(series, "tau_e", "(T, n)", n_t, n)
        self.joint_names = _get_names(series, "joint_names", "(n,)", n)
        self.clearance = _get_2d(series, "clearance", "(T, L)", n_t)
        n_links = int(self.clearance.shape[1])
        self.link_names = _get_names(series, "link_names", "(L,)", n_links)

        self.joint_limits: NDArray[np.float64] | None = None
        if "joint_limits" in series:
            limits = np.asarray(series["joint_limits"], dtype=float)
            if limits.shape != (n, 2):
                raise VffnullError(
                    f"series['joint_limits'] has shape {limits.shape}; expected shape (n, 2) "
                    f"= ({n}, 2): each joint's lower and upper limit [rad or m]"
                )
            self.joint_limits = limits

        self.obstacle_position: NDArray[np.float64] | None = None
        if "obstacle_position" in series:
            obstacles = np.asarray(series["obstacle_position"], dtype=float)
            if obstacles.ndim != 3 or obstacles.shape[0] != n_t or obstacles.shape[2] != 3:
                raise VffnullError(
                    f"series['obstacle_position'] has shape {obstacles.shape}; "
                    f"expected shape (T, O, 3) with T = {n_t}"
                )
            self.obstacle_position = obstacles

        self.axes = _parse_task_axes(task_axes, m)


def _get(series: Mapping[str, Any], key: str, shape: str) -> NDArray[Any]:
    """Return ``series[key]`` as an array, or raise naming the key and its expected shape."""
    if key not in series:
        hint = ""
        if key in ("joint_names", "link_names", "joint_limits", "obstacle_names"):
            hint = (
                " (the series of timeseries.npz have it, dict(np.load(path)); a "
                "SimulationResult's series lacks the names and limits)"
            )
        raise VffnullError(
            f"series is missing key {key!r}; expected an array of shape {shape}{hint}"
        )
    return np.asarray(series[key])


def _get_2d(
    series: Mapping[str, Any], key: str, shape: str, n_t: int, width: int | None = None
) -> NDArray[np.float64]:
    """Return ``series[key]`` as a float array of shape ``(n_t, width)`` (any width if None)."""
    value = _get(series, key, shape)
    if value.ndim != 2 or value.shape[0] != n_t or (width is not None and value.shape[1] != width):
        expected = f"({n_t}, {'*' if width is None else width})"
        raise VffnullError(
            f"series[{key!r}] has shape {value.shape}; expected shape {shape} = {expected}"
        )
    try:
        return value.astype(float)
    except (TypeError, ValueError) as exc:
        raise VffnullError(f"series[{key!r}] is not numeric: {exc}") from exc


def _get_names(series: Mapping[str, Any], key: str, shape: str, count: int) -> list[str]:
    """Return ``series[key]`` as a list of ``count`` strings."""
    value = _get(series, key, shape)
    if value.ndim != 1 or value.shape[0] != count:
        raise VffnullError(
            f"series[{key!r}] has shape {value.shape}; expected shape {shape} = ({count},)"
        )
    return [str(name) for name in value.tolist()]


def _parse_task_axes(task_axes: str, m: int) -> list[str]:
    """Split ``task_axes`` ("xy", or "x,y,rz") into ``m`` distinct axis names."""
    if "," in task_axes:
        names = [name.strip() for name in task_axes.split(",")]
    else:
        names = list(task_axes.strip())
    if len(names) != m or any(not name for name in names):
        raise VffnullError(
            f"task_axes {task_axes!r} names {len(names)} axes but series['x'] has m = {m} "
            "task components; expected one axis name per component (e.g. 'xy' or 'x,y')"
        )
    if len(set(names)) != len(names):
        raise VffnullError(f"task_axes {task_axes!r} repeats an axis name")
    return names
