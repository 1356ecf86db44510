"""Named views of one flat float buffer (the compiled step writes all its outputs into one)."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

__all__ = ["BufferViews", "buffer_view"]

#: name -> (start, stop, shape or None for a vector)
BufferViews = Mapping[str, tuple[int, int, tuple[int, ...] | None]]


def buffer_view(buf: np.ndarray, views: BufferViews, name: str) -> np.ndarray:
    """The slice of ``buf`` that holds ``name``, reshaped to its shape (a view, no copy)."""
    start, stop, shape = views[name]
    value = buf[start:stop]
    return value if shape is None else value.reshape(shape)
