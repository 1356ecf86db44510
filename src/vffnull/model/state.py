"""Validation of state vectors (configurations, velocities, joint values)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pinocchio as pin

from vffnull.errors import StateError

__all__ = [
    "NOT_REAL_KINDS",
    "UNIT_TOLERANCE",
    "as_real",
    "check_configuration",
    "check_vector",
    "off_circle",
]

#: what an array of numpy dtype kind K holds instead of real numbers, in words
NOT_REAL_KINDS = {
    "b": "booleans",
    "c": "complex numbers",
    "U": "strings",
    "S": "bytes",
    "O": "objects",
}

#: how far from 1 the norm of a continuous joint's (cos, sin) pair may be
UNIT_TOLERANCE = 1e-6


def as_real(value: object) -> float | None:
    """``value`` as a float if it is one real number (a Python or numpy int or float, not a
    bool), else None (the caller's error names the argument)."""
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        return None
    return float(value)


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
    if isinstance(values, np.ma.MaskedArray):
        raise StateError(f"{what}: a masked array; give plain numbers (fill the masked entries)")
    extra = f" ({unit})" if unit else ""
    if values is None:
        raise StateError(f"{what}: expected {size} entries{extra}, got None")
    try:
        raw = np.asarray(values)
        kind = raw.dtype.kind
        if kind in "bcUS":
            found = NOT_REAL_KINDS[kind]
            raise StateError(f"{what}: expected real numbers, got {found}: {values!r}")
        if kind == "O" and any(x is None for x in raw.ravel().tolist()):
            raise StateError(f"{what}: an entry is None, not a number: {values!r}")
        arr = np.asarray(values, dtype=float)
    except (TypeError, ValueError) as exc:
        raise StateError(f"{what}: not a vector of numbers: {values!r}") from exc
    if arr.shape != (size,):
        raise StateError(f"{what}: expected {size} entries{extra}, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        bad = [int(i) for i in np.flatnonzero(~np.isfinite(arr))]
        raise StateError(f"{what}: non-finite entries at indices {bad}: {arr[bad].tolist()}")
    return arr


def off_circle(model: pin.Model, q: np.ndarray) -> list[str]:
    """The continuous joints of ``model`` whose (cos, sin) pair in ``q`` (nq,) is not on the
    unit circle, each as ``"name (norm 2.0)"`` (empty when nq == nv: no such joint)."""
    if model.nq == model.nv or pin.isNormalized(model, q, UNIT_TOLERANCE):
        return []
    out = []
    for j in range(1, model.njoints):
        joint = model.joints[j]
        if joint.nq == 2 and joint.nv == 1:
            norm = float(np.hypot(q[joint.idx_q], q[joint.idx_q + 1]))
            if abs(norm - 1.0) > UNIT_TOLERANCE:
                out.append(f"{model.names[j]} (norm {norm:.9g})")
    return out


def check_configuration(model: pin.Model, values: object, what: str = "q") -> np.ndarray:
    """``values`` as a configuration of ``model``: ``check_vector`` of length nq, and each
    continuous joint's (cos, sin) pair on the unit circle.

    Raises:
        StateError: Wrong shape, non-finite entries, or a pair off the circle (the message
            names the joints and says how to make the pair).
    """
    q = check_vector(values, model.nq, what, "the configuration")  # type: ignore[arg-type]
    bad = off_circle(model, q)
    if bad:
        raise StateError(
            f"{what}: a continuous joint takes (cos a, sin a), on the unit circle; off it: "
            f"{', '.join(bad)} (normalise the pair, or build q from angles with "
            "Robot.configuration)"
        )
    return q
