"""The checks of :func:`vffnull.model.robot.load_robot`'s arguments: a wrong kind of value is
a :class:`~vffnull.errors.ModelError` naming the argument, not a TypeError from inside (the
task is checked by :meth:`vffnull.model.task.Task.parse`)."""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence

from vffnull.errors import ModelError
from vffnull.model.state import as_real

__all__ = ["check_load_arguments"]


def check_load_arguments(source: object, tip: object, locked: object, package_dirs: object) -> None:
    """Refuse arguments of the wrong kind (see the module docstring).

    Raises:
        ModelError: Naming the argument and what was given.
    """
    problems = (
        (isinstance(source, str | os.PathLike), "source must be a URDF path or a robot name"),
        (isinstance(tip, str), "tip must be a frame name (a str)"),
        (locked is None or isinstance(locked, Mapping), "locked must map joint names to values"),
    )
    given = (source, tip, locked)
    for (ok, what), value in zip(problems, given, strict=True):
        if not ok:
            raise ModelError(f"load_robot: {what}, got {value!r}")
    for name, value in (locked or {}).items():  # type: ignore[attr-defined]
        x = as_real(value)
        if x is None or not math.isfinite(x):
            raise ModelError(
                f"cannot lock joint {name!r} at {value!r}: a locked value is a finite number "
                "[rad or m]",
                argument="locked",
            )
    dirs = package_dirs
    if isinstance(dirs, str | os.PathLike) or not (
        isinstance(dirs, Sequence) and all(isinstance(d, str | os.PathLike) for d in dirs)
    ):
        raise ModelError(f"load_robot: package_dirs must be a list of folders, got {dirs!r}")
