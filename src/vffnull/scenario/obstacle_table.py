"""Validation of the ``[[obstacles]]`` array of a scenario file.

Each obstacle becomes an :class:`~.specs.ObstacleSpec`; the sizes it takes depend on its shape
(:data:`~.schema.SHAPE_SIZES`).
"""

from __future__ import annotations

from typing import Literal, cast

from vffnull.scenario.checks import Checker, found
from vffnull.scenario.schema import OBSTACLE, SHAPE_SIZES, SIZE_KEYS
from vffnull.scenario.sections import XYZ, Raw
from vffnull.scenario.specs import ObstacleSpec

__all__ = ["obstacles"]


def obstacles(
    c: Checker, value: object, duration: float
) -> tuple[tuple[ObstacleSpec, ...], list[Raw]]:
    """``[[obstacles]]``: uniquely named, each with the size keys of its shape."""
    if not isinstance(value, list | tuple):
        raise c.fail("obstacles", f"expected an array of tables ([[obstacles]]), {found(value)}")
    specs: list[ObstacleSpec] = []
    raws: list[Raw] = []
    seen: dict[str, int] = {}
    for i, item in enumerate(value):
        path = f"obstacles[{i}]"
        d = c.table(item, path, OBSTACLE)
        name = c.string(d["name"], f"{path}.name")
        if name in seen:
            raise c.fail(
                f"{path}.name",
                f"duplicate obstacle name {name!r} (already used by obstacles[{seen[name]}]); "
                "obstacle names must be unique",
            )
        seen[name] = i
        shape = c.string(d["shape"], f"{path}.shape", choices=tuple(SHAPE_SIZES))
        sizes = SHAPE_SIZES[shape]
        takes = " and ".join(repr(s) for s in sizes)
        for key in SIZE_KEYS:
            if key in d and key not in sizes:
                raise c.fail(
                    f"{path}.{key}", f"{key!r} is not a size of a {shape}; a {shape} takes {takes}"
                )
        for key in sizes:
            if key not in d:
                raise c.fail(
                    f"{path}.{key}", f"missing required key {key!r}: a {shape} takes {takes}"
                )
        raw: Raw = {"name": name, "shape": shape}
        scalars: dict[str, float | None] = {"radius": None, "length": None}
        for key in scalars:
            if key in sizes:
                scalars[key] = raw[key] = c.number(
                    d[key], f"{path}.{key}", minimum=0.0, strict=True
                )
        size = None
        if "size" in sizes:
            s = c.numbers(
                d["size"], f"{path}.size", length=3, length_text=XYZ, minimum=0.0, strict=True
            )
            size = (s[0], s[1], s[2])
            raw["size"] = list(s)
        position = c.trajectory(
            d["position"], f"{path}.position", length=3, length_text=XYZ, duration=duration
        )
        raw["position"] = list(d["position"])
        color = None
        if "color" in d:
            col = c.numbers(
                d["color"],
                f"{path}.color",
                length=3,
                length_text="red, green, blue",
                minimum=0.0,
                maximum=1.0,
                inclusive_maximum=True,
            )
            color = (col[0], col[1], col[2])
            raw["color"] = list(col)
        specs.append(
            ObstacleSpec(
                name=name,
                shape=cast(Literal["sphere", "cylinder", "box", "capsule"], shape),
                radius=scalars["radius"],
                length=scalars["length"],
                size=size,
                position=position,
                color=color,
            )
        )
        raws.append(raw)
    return tuple(specs), raws
