"""The obstacle positions a field step takes, and the error for positions it cannot take."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from vffnull.errors import StateError

__all__ = ["positions_error"]


def positions_error(obstacle_positions: object, names: Sequence[str]) -> StateError:
    """The error for ``obstacle_positions`` that are not finite numbers of shape (O, 3).

    Args:
        obstacle_positions: What the caller passed.
        names: The obstacles' names, in order (O of them).

    Returns:
        A :class:`~vffnull.errors.StateError` naming the argument, the shape found, the shape
        expected and the obstacles (or the obstacles whose rows are not finite).
    """
    expected = (len(names), 3)
    rows = "one row of x, y, z [m] per obstacle, in order: " + (", ".join(names) or "none")
    try:
        positions = np.array(obstacle_positions, dtype=float)
    except (TypeError, ValueError) as exc:
        return StateError(
            f"obstacle_positions is not an array of numbers of shape {expected}: {exc} ({rows})"
        )
    if positions.shape != expected:
        return StateError(
            f"obstacle_positions has shape {positions.shape}, expected {expected} ({rows})"
        )
    bad = [names[int(o)] for o in np.flatnonzero(~np.all(np.isfinite(positions), axis=1))]
    return StateError(
        f"obstacle_positions is not finite for obstacle(s) {', '.join(bad)}: {positions.tolist()}"
    )
