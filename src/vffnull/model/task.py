"""The task: which world-frame components of the tip position are controlled."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vffnull.errors import ModelError

__all__ = ["Task"]

_AXES = "xyz"


@dataclass(frozen=True)
class Task:
    """A non-empty subset of the tip position's x, y, z components (world frame).

    Attributes:
        axes: The components, in x, y, z order, e.g. ``"xy"``.
        rows: Their row indices in a translational Jacobian, shape (m,).
    """

    axes: str
    rows: tuple[int, ...]

    @classmethod
    def parse(cls, text: str) -> Task:
        """Parse a task such as ``"xy"`` or ``"xyz"``.

        Raises:
            ModelError: Empty, repeated or unknown components, or components out of x, y, z
                order.
        """
        if not isinstance(text, str) or not text:
            raise ModelError(
                f"task {text!r}: give a non-empty subset of 'xyz', e.g. 'xy'", argument="task"
            )
        bad = sorted(set(text) - set(_AXES))
        if bad:
            raise ModelError(
                f"task {text!r}: unknown component(s) {', '.join(map(repr, bad))}; "
                "valid components are x, y, z (world frame)",
                argument="task",
            )
        if len(set(text)) != len(text):
            raise ModelError(f"task {text!r}: a component is repeated", argument="task")
        axes = "".join(a for a in _AXES if a in text)
        if axes != text:
            # (the reference, gains and every task array are in x, y, z order: 'zx' taken as
            # 'xz' would read a reference [z, x] as [x, z])
            raise ModelError(
                f"task {text!r}: write the components in x, y, z order, {axes!r}; the "
                "reference and the gains then list them in that order",
                argument="task",
            )
        return cls(axes, tuple(_AXES.index(a) for a in axes))

    @property
    def dim(self) -> int:
        """m, the task dimension."""
        return len(self.rows)

    def select(self, vec3: np.ndarray) -> np.ndarray:
        """The task components of a 3-vector (or rows of a 3 x n matrix)."""
        return vec3[list(self.rows)]
