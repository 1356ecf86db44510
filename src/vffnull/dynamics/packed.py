"""Read-only views of the kernels' packed outputs, at the offsets :mod:`vffnull.kernel.layout`
states."""

from __future__ import annotations

from functools import cache
from itertools import pairwise

import numpy as np

from vffnull.kernel import decomposition_offsets, torque_offsets

__all__ = ["decomposition_slices", "freeze", "part", "torque_slices"]


def freeze(a: np.ndarray) -> np.ndarray:
    """``a`` itself, made read-only (for arrays that nothing else holds)."""
    a.setflags(write=False)
    return a


@cache
def decomposition_slices(n: int, m: int) -> tuple[tuple[int, int], ...]:
    """(start, stop) of each part of a packed decomposition, in the kernel's order."""
    o = [int(x) for x in decomposition_offsets(n, m)]
    return tuple(pairwise(o))


@cache
def torque_slices(n: int, m: int, k: int) -> tuple[tuple[int, int], ...]:
    """(start, stop) of each part of a packed torque, in the kernel's order."""
    o = [int(x) for x in torque_offsets(n, m, k)]
    return tuple(pairwise(o))


def part(
    buf: np.ndarray, span: tuple[int, int], shape: tuple[int, ...] | None = None
) -> np.ndarray:
    """The slice ``span`` of a read-only buffer, reshaped (a read-only view)."""
    view = buf[span[0] : span[1]]
    return view if shape is None else view.reshape(shape)
