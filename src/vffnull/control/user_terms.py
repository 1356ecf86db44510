"""What the controller does around a user's null-space term.

A term of the user's (any term that is not one of vffnull's own) is code the controller does
not know, so at each step:

- it gets a read-only context (:func:`read_only_context`): read-only views of the step's arrays
  (q, v, and every array of ``ctx.terms``) and a read-only copy of the obstacle positions, so
  that writing into them (``tau = ctx.v; tau *= -20``) raises instead of changing the task
  torque;
- its torque is checked (:func:`user_torque`): exactly n real, finite numbers; a scalar, a
  (1, n) array, a bool, a string or a complex number is refused rather than spread over the
  joints or cast;
- an exception it raises becomes a :class:`~vffnull.errors.TermError` naming the term, with the
  term's own exception as its cause (the simulator ends the run ``"failed"`` on it and keeps
  what it logged).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from vffnull.control.context import StepContext
from vffnull.dynamics import Terms
from vffnull.errors import TermError

__all__ = ["read_only_context", "user_torque"]


def _read_only(a: np.ndarray) -> np.ndarray:
    a.flags.writeable = False
    return a


def _read_only_view(a: np.ndarray) -> np.ndarray:
    view = a.view()
    view.flags.writeable = False
    return view


def read_only_context(ctx: StepContext) -> StepContext:
    """``ctx`` with read-only views of the step's arrays and a read-only copy of the obstacle
    positions. The arrays themselves stay as they are: the compiled law takes them as it
    always does (a read-only array would be another signature, compiled anew), and the
    caller's positions are left alone."""
    terms = Terms(*(_read_only_view(a) for a in ctx.terms))
    try:
        positions = np.array(ctx.obstacle_positions, dtype=float)
    except (TypeError, ValueError):
        positions = ctx.obstacle_positions  # (not positions at all: the field names them)
    else:
        positions.flags.writeable = False
    return ctx._replace(q=terms.q, v=terms.v, terms=terms, obstacle_positions=positions)


def user_torque(
    name: str,
    evaluate: Callable[[StepContext], Any] | None,
    torque_of: Callable[[StepContext], Any],
    ctx: StepContext,
    reports: dict[str, Any],
    n: int,
) -> np.ndarray:
    """A user's term's torque [N m], (n,), checked (module docstring); its report, if it
    reports one, goes into ``reports[name]``.

    Raises:
        TermError: The term raised, or returned something else than n finite real numbers.
    """
    try:
        if evaluate is not None:
            out = evaluate(ctx)
            value, reports[name] = out
        else:
            value = torque_of(ctx)
    except Exception as exc:
        raise TermError(f"null-space term {name!r} raised {type(exc).__name__}: {exc}") from exc
    where = f"null-space term {name!r}: its torque must be {n} finite numbers [N m], one per joint"
    if isinstance(value, str | bytes) or value is None:
        raise TermError(f"{where}, got {type(value).__name__}")
    if isinstance(value, np.ma.MaskedArray):  # (np.asarray would drop its mask)
        raise TermError(f"{where}, got a masked array (fill its masked entries)")
    try:
        array = np.asarray(value)
        if array.dtype.kind not in "fiu":
            raise TermError(f"{where}, got an array of dtype {array.dtype}")
        if array.shape != (n,):
            raise TermError(f"{where}, got shape {array.shape}")
        array = array.astype(float, copy=False)
    except (TypeError, ValueError, RuntimeError) as exc:  # (ragged lists, a failing __array__)
        raise TermError(f"{where}, got {type(value).__name__}: {exc}") from exc
    if not np.all(np.isfinite(array)):
        bad = [int(i) for i in np.flatnonzero(~np.isfinite(array))]
        raise TermError(f"{where}, got non-finite entries at joints {bad}: {array[bad].tolist()}")
    return array
