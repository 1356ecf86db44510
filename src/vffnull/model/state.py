"""Validation of state vectors (configurations, velocities, joint values)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from vffnull.errors import StateError

__all__ = ["check_vector"]


def check_vector(
    values: Sequence[float] | np.ndarray, size: int, what: str, unit: str = ""
) -> np.ndarray:
    """Return ``values`` as a finite float vector of length ``size``.

    Args:
        values: The vector.
        size: Its expected length.
        what: Its name, for the message (e.g. ``"q"``).
        unit: What one entry is, for the message.

    Raises:
        StateError: Wrong shape or non-finite entries.
    """
    try:
        arr = np.asarray(values, dtype=float)
    except (TypeError, ValueError) as exc:
        raise StateError(f"{what}: not a vector of numbers: {values!r}") from exc
    if arr.shape != (size,):
        extra = f" ({unit})" if unit else ""
        raise StateError(f"{what}: expected {size} entries{extra}, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        bad = [int(i) for i in np.flatnonzero(~np.isfinite(arr))]
        raise StateError(f"{what}: non-finite entries at indices {bad}: {arr[bad].tolist()}")
    return arr
