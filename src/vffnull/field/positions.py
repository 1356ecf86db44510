"""The obstacle positions a field step takes, and the error for positions it cannot take."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from vffnull.errors import StateError
from vffnull.model.state import NOT_REAL_KINDS
from vffnull.obstacles.obstacle import POSITION_MAX

__all__ = ["POSITION_MAX", "PositionsError", "out_of_range", "positions_error", "real_positions"]


class PositionsError(StateError):
    """Obstacle positions a field step cannot take (the message names the obstacles); a run
    whose obstacle path leaves the field's range ends ``"failed"``, naming it."""


def out_of_range(positions: np.ndarray) -> bool:
    """Whether an entry of ``positions`` (O, 3) [m] is not finite or beyond POSITION_MAX."""
    return not bool(np.all(np.abs(positions) <= POSITION_MAX))


def _rows(names: Sequence[str]) -> str:
    """What obstacle_positions must hold, for messages."""
    return "one row of x, y, z [m] per obstacle, in order: " + (", ".join(names) or "none")


def real_positions(obstacle_positions: object, names: Sequence[str]) -> np.ndarray:
    """``obstacle_positions`` as a new float array, if it holds real numbers (its shape and
    values are checked by the caller).

    Raises:
        PositionsError: A masked array, booleans, strings, complex numbers or other objects
            (the message names the argument and the obstacles).
    """
    rows = _rows(names)
    if isinstance(obstacle_positions, np.ma.MaskedArray):
        raise PositionsError(f"obstacle_positions is a masked array; give plain numbers ({rows})")
    try:
        kind = np.asarray(obstacle_positions).dtype.kind
    except (TypeError, ValueError):  # (ragged: not an array of numbers at all)
        raise positions_error(obstacle_positions, names) from None
    if kind not in "fiu":
        raise PositionsError(
            f"obstacle_positions: expected real numbers, got {NOT_REAL_KINDS.get(kind, kind)}: "
            f"{obstacle_positions!r} ({rows})"
        )
    try:
        return np.array(obstacle_positions, dtype=float)
    except (TypeError, ValueError):
        raise positions_error(obstacle_positions, names) from None


def positions_error(obstacle_positions: object, names: Sequence[str]) -> PositionsError:
    """The error for ``obstacle_positions`` that are not numbers of shape (O, 3), finite and
    within ±:data:`POSITION_MAX`.

    Args:
        obstacle_positions: What the caller passed.
        names: The obstacles' names, in order (O of them).

    Returns:
        A :class:`~vffnull.errors.StateError` naming the argument, the shape found, the shape
        expected and the obstacles (or the obstacles whose rows are not finite).
    """
    expected = (len(names), 3)
    rows = _rows(names)
    try:
        positions = np.array(obstacle_positions, dtype=float)
    except (TypeError, ValueError) as exc:
        return PositionsError(
            f"obstacle_positions is not an array of numbers of shape {expected}: {exc} ({rows})"
        )
    if positions.shape != expected:
        return PositionsError(
            f"obstacle_positions has shape {positions.shape}, expected {expected} ({rows})"
        )
    bad = [names[int(o)] for o in np.flatnonzero(~np.all(np.isfinite(positions), axis=1))]
    if bad:
        return PositionsError(
            f"obstacle_positions is not finite for obstacle(s) {', '.join(bad)}: "
            f"{positions.tolist()}"
        )
    far = [names[int(o)] for o in np.flatnonzero(np.any(np.abs(positions) > POSITION_MAX, axis=1))]
    return PositionsError(
        f"obstacle_positions has a coordinate beyond ±{POSITION_MAX:g} m for obstacle(s) "
        f"{', '.join(far)}: {positions.tolist()} (coal's distances overflow out there)"
    )
