"""Gains: a scalar for every entry, one value per entry, or an inertia-scaled table.

The length of some gains (``controller.K_theta``: the redundancy ``r``; ``controller.Kv``: the
number of joints ``n``) is only known once the robot is loaded, so the scenario keeps them as given
and :func:`resolve_gain` expands them then.

``controller.Kp`` and ``controller.K_theta`` may also be ``{ rate = R }`` [1/s] (Kp = R Lambda(q),
K_theta = R Xi(q), recomputed at every step) and ``controller.Kv`` ``{ omega = W }`` [rad/s]
(Kv = W^2 M(q)); see :mod:`vffnull.control.gains`.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from vffnull.control.gains import OMEGA_MAX, RATE_MAX, Omega, Rate
from vffnull.errors import ScenarioError

__all__ = ["Gain", "PlainGain", "gain_text", "inertial_gain", "plain_gain", "resolve_gain"]

#: A constant gain as written in a scenario: one number for every entry, or one per entry.
PlainGain = float | tuple[float, ...]
#: A gain as written in a scenario: a constant gain or an inertia-scaled one.
Gain = PlainGain | Rate | Omega


def inertial_gain(value: Mapping[str, Any], path: str, source: str, key: str) -> Rate | Omega:
    """The table ``{ rate = R }`` (``key = "rate"``) or ``{ omega = W }`` (``"omega"``).

    Raises:
        ScenarioError: Another key, or a value that is not a finite number > 0.
    """
    if key == "omega":
        kind = "omega [rad/s]: Kv = W^2 M(q)"
    elif path.endswith("K_theta"):
        kind = "a rate [1/s]: K_theta = R Xi(q)"
    else:
        kind = "a rate [1/s]: Kp = R Lambda(q)"
    if set(value) != {key}:
        raise ScenarioError(
            f"{source}: {path}: expected a number, an array of numbers or {{ {key} = ... }} "
            f"({kind}), found a table with keys {sorted(map(str, value))}"
        )
    number = value[key]
    ok = isinstance(number, int | float) and not isinstance(number, bool)
    if ok:
        try:
            return Rate(float(number)) if key == "rate" else Omega(float(number))
        except (ScenarioError, OverflowError):
            pass
    bound, unit = (RATE_MAX, "1/s") if key == "rate" else (OMEGA_MAX, "rad/s")
    raise ScenarioError(
        f"{source}: {path}.{key}: expected a number > 0 and <= {bound:g} [{unit}], found {number!r}"
    )


def plain_gain(gain: Gain) -> float | list[float] | dict[str, float]:
    """A gain in its JSON / TOML form (the scenario's ``raw``)."""
    if isinstance(gain, Rate):
        return {"rate": gain.rate}
    if isinstance(gain, Omega):
        return {"omega": gain.omega}
    return list(gain) if isinstance(gain, tuple) else gain


def gain_text(gain: Gain) -> str:
    """A gain as a scenario writes it, for messages: ``5``, ``[1, 2]``, ``{ rate = 20 }``."""
    if isinstance(gain, Rate):
        return f"{{ rate = {gain.rate:g} }}"
    if isinstance(gain, Omega):
        return f"{{ omega = {gain.omega:g} }}"
    if isinstance(gain, tuple):
        if len(set(gain)) == 1:
            return f"{gain[0]:g}"
        return "[" + ", ".join(f"{g:g}" for g in gain) + "]"
    return f"{gain:g}"


def resolve_gain(
    gain: PlainGain, n: int, field: str, source: str = "<scenario>", what: str = "entries"
) -> tuple[float, ...]:
    """A constant gain as ``n`` entries: a scalar repeated, or an array checked to have
    length ``n``.

    Used by the assembler once the robot is loaded (``controller.K_theta`` needs the
    redundancy ``r``, ``controller.Kv`` the number of joints ``n``).

    Args:
        gain: A scalar or a tuple.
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
