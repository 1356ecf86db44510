"""Gains: a scalar for every entry, or one value per entry.

The length of some gains (``controller.K_theta``: the redundancy ``r``; ``controller.Kv``: the
number of joints ``n``) is only known once the robot is loaded, so the scenario keeps them as given
and :func:`resolve_gain` expands them then.
"""

from __future__ import annotations

from vffnull.errors import ScenarioError

__all__ = ["Gain", "resolve_gain"]

#: A gain as written in a scenario: one number for every entry, or one number per entry.
Gain = float | tuple[float, ...]


def resolve_gain(
    gain: Gain, n: int, field: str, source: str = "<scenario>", what: str = "entries"
) -> tuple[float, ...]:
    """A gain as ``n`` entries: a scalar repeated, or an array checked to have length ``n``.

    Used by the assembler once the robot is loaded (``controller.K_theta`` needs the
    redundancy ``r``, ``controller.Kv`` the number of joints ``n``).

    Args:
        gain: A scalar or a tuple, as in :class:`~vffnull.scenario.ControllerSpec`.
        n: The number of entries wanted.
        field: The key path, for messages (``"controller.Kv"``).
        source: The scenario file, for messages.
        what: What ``n`` is, for messages (``"number of joints n"``).

    Returns:
        The ``n`` entries.

    Raises:
        ScenarioError: An array of another length.
    """
    if isinstance(gain, tuple | list):
        if len(gain) != n:
            raise ScenarioError(
                f"{source}: {field}: expected a scalar or {n} entries ({what} = {n} for this "
                f"robot), found {len(gain)}: {list(gain)!r}"
            )
        return tuple(float(g) for g in gain)
    return (float(gain),) * n
