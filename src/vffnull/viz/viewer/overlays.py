"""The virtual force field's link-obstacle pairs as the 3-D view draws them.

:class:`OverlayFrame` holds the pairs at one time (live view), :class:`Overlays` over a run
(replay). Each is built by its own constructor, which checks its inputs and keeps read-only
float and bool arrays of its own, exposed as read-only properties.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from vffnull.errors import StateError

__all__ = ["OverlayFrame", "Overlays"]

_PAIR_ARRAYS = ("witness_link", "witness_obstacle", "force")


def _read_only(a: NDArray[Any]) -> NDArray[Any]:
    """``a`` (an array of the record's own), made read-only."""
    a.setflags(write=False)
    return a


class OverlayFrame:
    """The virtual force field's link-obstacle pairs at one time.

    Non-finite entries (pairs without witness points) are replaced by finite numbers
    (``np.nan_to_num``); only active pairs are drawn.

    Args:
        witness_link: Closest point on the link, per pair, shape (P, 3) [m].
        witness_obstacle: Closest point on the obstacle, per pair, shape (P, 3) [m].
        force: Force of the field on the link at its witness point, per pair, shape (P, 3) [N].
        active: Whether the pair is within the field's range eta0 (only active pairs are
            drawn), shape (P,).

    Raises:
        StateError: An array with another number of pairs than ``active``.
    """

    __slots__ = ("_active", "_force", "_witness_link", "_witness_obstacle")

    def __init__(
        self,
        witness_link: ArrayLike,
        witness_obstacle: ArrayLike,
        force: ArrayLike,
        active: ArrayLike,
    ) -> None:
        act = np.array(active, dtype=bool).reshape(-1)
        p = act.shape[0]
        given = {"witness_link": witness_link, "witness_obstacle": witness_obstacle, "force": force}
        arrays = {}
        for name in _PAIR_ARRAYS:
            arr = np.nan_to_num(np.asarray(given[name], dtype=float).reshape(-1, 3))
            if arr.shape[0] != p:
                raise StateError(f"OverlayFrame.{name} must have shape ({p}, 3), got {arr.shape}")
            arrays[name] = _read_only(arr)
        self._witness_link = arrays["witness_link"]
        self._witness_obstacle = arrays["witness_obstacle"]
        self._force = arrays["force"]
        self._active = _read_only(act)

    @property
    def witness_link(self) -> NDArray[np.float64]:
        """Closest point on the link, per pair, shape (P, 3) [m], read-only."""
        return self._witness_link

    @property
    def witness_obstacle(self) -> NDArray[np.float64]:
        """Closest point on the obstacle, per pair, shape (P, 3) [m], read-only."""
        return self._witness_obstacle

    @property
    def force(self) -> NDArray[np.float64]:
        """Force of the field on the link, per pair, shape (P, 3) [N], read-only."""
        return self._force

    @property
    def active(self) -> NDArray[np.bool_]:
        """Whether the pair is within the field's range eta0, shape (P,), read-only."""
        return self._active

    @property
    def n_pairs(self) -> int:
        """Number of pairs P."""
        return int(self._active.shape[0])


class Overlays:
    """The virtual force field's link-obstacle pairs over a run.

    Inactive pairs may hold NaN (no witness point): they are never drawn, and their entries are
    replaced by finite numbers (``np.nan_to_num``).

    Args:
        witness_link: Closest point on the link, shape (T, P, 3) [m].
        witness_obstacle: Closest point on the obstacle, shape (T, P, 3) [m].
        force: Force of the field on the link at its witness point, shape (T, P, 3) [N].
        active: Whether the pair is within range eta0 at that time, shape (T, P).
        pair_names: Optional names of the P pairs (e.g. ``"link3-disk"``), for the scene tree.

    Raises:
        StateError: Arrays of other shapes, non-finite entries for active pairs, or a number of
            names other than P.
    """

    __slots__ = ("_active", "_force", "_pair_names", "_witness_link", "_witness_obstacle")

    def __init__(
        self,
        witness_link: ArrayLike,
        witness_obstacle: ArrayLike,
        force: ArrayLike,
        active: ArrayLike,
        pair_names: Sequence[str] = (),
    ) -> None:
        act = np.array(active, dtype=bool)
        if act.ndim != 2:
            raise StateError(f"Overlays.active must have shape (T, P), got {act.shape}")
        t, p = act.shape
        given = {"witness_link": witness_link, "witness_obstacle": witness_obstacle, "force": force}
        arrays = {}
        for name in _PAIR_ARRAYS:
            arr = np.asarray(given[name], dtype=float)
            if arr.shape != (t, p, 3):
                raise StateError(f"Overlays.{name} must have shape ({t}, {p}, 3), got {arr.shape}")
            bad = ~np.all(np.isfinite(arr), axis=2) & act
            if np.any(bad):
                raise StateError(f"Overlays.{name} has non-finite entries for active pairs")
            arrays[name] = _read_only(np.nan_to_num(arr))
        names = tuple(str(n) for n in pair_names)
        if names and len(names) != p:
            raise StateError(f"Overlays.pair_names must have {p} names, got {len(names)}")
        self._witness_link = arrays["witness_link"]
        self._witness_obstacle = arrays["witness_obstacle"]
        self._force = arrays["force"]
        self._active = _read_only(act)
        self._pair_names = names

    @property
    def witness_link(self) -> NDArray[np.float64]:
        """Closest point on the link, shape (T, P, 3) [m], read-only."""
        return self._witness_link

    @property
    def witness_obstacle(self) -> NDArray[np.float64]:
        """Closest point on the obstacle, shape (T, P, 3) [m], read-only."""
        return self._witness_obstacle

    @property
    def force(self) -> NDArray[np.float64]:
        """Force of the field on the link at its witness point, shape (T, P, 3) [N], read-only."""
        return self._force

    @property
    def active(self) -> NDArray[np.bool_]:
        """Whether the pair is within range eta0 at that time, shape (T, P), read-only."""
        return self._active

    @property
    def pair_names(self) -> tuple[str, ...]:
        """Names of the P pairs, or ``()``."""
        return self._pair_names

    @property
    def n_pairs(self) -> int:
        """Number of pairs P."""
        return int(self._active.shape[1])

    def frame(self, k: int) -> OverlayFrame:
        """The pairs at time index ``k``."""
        return OverlayFrame(
            self._witness_link[k], self._witness_obstacle[k], self._force[k], self._active[k]
        )
