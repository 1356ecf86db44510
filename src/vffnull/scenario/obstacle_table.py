"""Validation of the ``[[obstacles]]`` array of a scenario file.

Each obstacle becomes an :class:`~.specs.ObstacleSpec`; the shape names and the sizes each shape
takes (with their rules) come from the shape registry (:data:`vffnull.obstacles.shapes.SHAPES`).
"""

from __future__ import annotations

from typing import Any

from vffnull.obstacles.shapes import SHAPES, SIZE_KEYS, shape_names
from vffnull.scenario.checks import Checker, found
from vffnull.scenario.schema import OBSTACLE, XYZ
from vffnull.scenario.specs import ObstacleSpec

__all__ = ["obstacles"]


def obstacles(c: Checker, value: object) -> tuple[tuple[ObstacleSpec, ...], list[dict[str, Any]]]:
    """``[[obstacles]]``: uniquely named, each with the size keys of its shape."""
    if not isinstance(value, list | tuple):
        raise c.fail("obstacles", f"expected an array of tables ([[obstacles]]), {found(value)}")
    specs: list[ObstacleSpec] = []
    raws: list[dict[str, Any]] = []
    seen: dict[str, int] = {}
    for i, item in enumerate(value):
        path = f"obstacles[{i}]"
        d = c.table(item, path, OBSTACLE)
        name = c.name(d["name"], f"{path}.name")
        if name in seen:
            raise c.fail(
                f"{path}.name",
                f"duplicate obstacle name {name!r} (already used by obstacles[{seen[name]}]); "
                "obstacle names must be unique",
            )
        seen[name] = i
        shape = c.string(d["shape"], f"{path}.shape", choices=shape_names())
        entry = SHAPES[shape]
        takes = entry.takes
        for other in SIZE_KEYS:
            if other in d and other not in entry.size_names:
                raise c.fail(
                    f"{path}.{other}",
                    f"{other!r} is not a size of a {shape}; a {shape} takes {takes}",
                )
        raw: dict[str, Any] = {"name": name, "shape": shape}
        sizes: dict[str, Any] = dict.fromkeys(SIZE_KEYS)
        for key in entry.sizes:
            where = f"{path}.{key.name}"
            if key.name not in d:
                raise c.fail(where, f"missing required key {key.name!r}: a {shape} takes {takes}")
            if key.count == 1:
                sizes[key.name] = raw[key.name] = c.number(
                    d[key.name], where, minimum=0.0, strict=True
                )
            else:
                values = c.numbers(
                    d[key.name],
                    where,
                    length=key.count,
                    length_text=key.entries,
                    minimum=0.0,
                    strict=True,
                )
                sizes[key.name] = values
                raw[key.name] = list(values)
        position = c.trajectory(d["position"], f"{path}.position", length=3, length_text=XYZ)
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
        specs.append(ObstacleSpec(name=name, shape=shape, position=position, color=color, **sizes))
        raws.append(raw)
    return tuple(specs), raws
