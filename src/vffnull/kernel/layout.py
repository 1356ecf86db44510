"""The layout of the step kernel's output buffer and its status codes."""

from __future__ import annotations

import numpy as np

__all__ = ["STATUS_FAILED", "STATUS_OK", "STATUS_SINGULAR", "layout"]

STATUS_OK = 0
STATUS_SINGULAR = 1  # sigma_min below the threshold: the caller applies the policy
STATUS_FAILED = 2  # a factorisation failed: the caller takes the numpy path

_SCALARS = 2  # sigma_min, leakage


def layout(n: int, m: int) -> dict[str, tuple[int, tuple[int, ...]]]:
    """Offsets and shapes of the kernel's output buffer: name -> (offset, shape)."""
    r = n - m
    shapes: list[tuple[str, tuple[int, ...]]] = [
        ("tau", (n,)),
        ("tau_task", (n,)),
        ("tau_null", (n,)),
        ("tau_field", (n,)),
        ("e", (m,)),
        ("s", (m,)),
        ("F_x", (m,)),
        ("F_theta", (r,)),
        ("J_N", (n, r)),
        ("dJ_N", (n, r)),
        ("Lambda", (m, m)),
        ("J_sharp", (n, m)),
        ("Xi", (r, r)),
        ("J_N_sharp", (r, n)),
        ("theta", (r,)),
        ("J", (m, n)),
        ("dJ", (m, n)),
        ("x", (m,)),
        ("nle", (n,)),
        ("scalars", (_SCALARS,)),
    ]
    out: dict[str, tuple[int, tuple[int, ...]]] = {}
    k = 0
    for name, shape in shapes:
        out[name] = (k, shape)
        k += int(np.prod(shape))
    out["size"] = (k, ())
    return out
