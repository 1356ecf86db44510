"""Whether numba's on-disk cache already holds the compiled step (to warn before a compile)."""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["cache_present"]


def cache_present() -> bool:
    """True when the compiled :func:`~vffnull.kernel.decompose` is in numba's cache.

    Looks where numba writes with ``cache=True``: ``NUMBA_CACHE_DIR`` if set, else the
    ``__pycache__`` folder beside the kernel's source. A False answer means that the next run
    compiles the kernels first (about 20-30 s on a 2-core machine, once).
    """
    pattern = "decompose.decompose-*.nbc"
    custom = os.environ.get("NUMBA_CACHE_DIR")
    if custom:
        return any(Path(custom).glob(f"**/{pattern}"))
    return any((Path(__file__).resolve().parent / "__pycache__").glob(pattern))
