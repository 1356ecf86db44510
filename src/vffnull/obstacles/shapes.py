"""The obstacle shapes, one registry entry each: its sizes, its coal geometry, its viewer geometry.

Every reader of obstacle shapes reads :data:`SHAPES`: :class:`~vffnull.obstacles.Obstacle`
(validation and :meth:`~vffnull.obstacles.Obstacle.geometry`, hence the field), the scenario
schema (the valid shape names, the size keys each shape takes) and the viewer (the three.js
geometry of an obstacle, from :meth:`Shape.viewer_geometry`). Adding a shape is one entry in
``_REGISTRY`` below, plus its test.

Sizes: a shape takes some of the size keys of :data:`SIZE_KEYS` (``radius``, ``length``,
``size``), all required, all lengths > 0 [m]. These keys are the size fields of
:class:`~vffnull.obstacles.Obstacle`, :class:`~vffnull.scenario.ObstacleSpec` and the viewer's
``ObstacleShape``; a shape that needs another kind of size needs a new :class:`SizeKey` here and
that field in those three records.

Viewer geometry is plain data (``obstacles`` sits below ``viz`` and does not import it): a dict
with a ``"kind"`` and its dimensions [m], centred at the obstacle's position, which the viewer
turns into three.js JSON:

- ``{"kind": "sphere", "radius": r}``;
- ``{"kind": "box", "size": (x, y, z)}``, axis-aligned edge lengths;
- ``{"kind": "cylinder", "radius_top": r1, "radius_bottom": r0, "height": h}``, axis along world
  z, ``radius_top`` at ``+h/2`` (a cone has ``radius_top = 0``, like coal's ``Cone``);
- ``{"kind": "capsule", "radius": r, "length": l}``, axis along world z, ``l`` between the
  centres of its two caps.

Every shape is centred at its position and translates only; cylinders, capsules and cones have
their axis along world z (the paper's disk is a cylinder whose axis is normal to the plane of
motion).
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any, cast

import coal

from vffnull.errors import ScenarioError

__all__ = [
    "SHAPES",
    "SHAPE_SIZES",
    "SIZE_KEYS",
    "VIEWER_KINDS",
    "Shape",
    "SizeKey",
    "SizeValue",
    "Sizes",
    "half_extent_of",
    "shape_names",
]

#: One size: a length [m], or a tuple of lengths [m] (a box's edges).
SizeValue = float | tuple[float, ...]

#: The validated sizes of one obstacle, by size key.
Sizes = Mapping[str, SizeValue]


@dataclass(frozen=True)
class SizeKey:
    """A size key of the obstacle shapes: one length > 0 [m], or ``count`` of them.

    Attributes:
        name: The key, as in scenario files (``"radius"``).
        meaning: What it measures, for messages and documentation.
        count: 1 for one number, else the number of entries of an array.
        entries: What the entries of an array are (``"x, y, z"``); empty for one number.
    """

    name: str
    meaning: str
    count: int = 1
    entries: str = ""

    @property
    def rule(self) -> str:
        """The rule in words: ``radius > 0 [m]``, ``size = 3 values > 0 [m] (x, y, z)``."""
        if self.count == 1:
            return f"{self.name} > 0 and <= {SIZE_MAX:g} [m]"
        return f"{self.name} = {self.count} values > 0 and <= {SIZE_MAX:g} [m] ({self.entries})"

    def problem(self, value: object) -> str | None:
        """Why ``value`` is not a valid size (None: not given), or None if it is one."""
        if self.count == 1:
            ok = _positive_length(value)
        else:
            ok = (
                isinstance(value, tuple | list)
                and len(value) == self.count
                and all(_positive_length(x) for x in value)
            )
        return None if ok else f"needs {self.rule}, got {value!r}"

    def convert(self, value: object) -> SizeValue:
        """``value`` as a float, or a tuple of floats for an array.

        Raises:
            ScenarioError: If :meth:`problem` refuses ``value``.
        """
        why = self.problem(value)
        if why is not None:
            raise ScenarioError(f"{self.name}: {why}")
        if self.count == 1:
            return float(cast(float, value))
        return tuple(float(x) for x in cast(list[float], value))


def _positive_length(x: object) -> bool:
    """A finite real number > 0 and <= :data:`SIZE_MAX` (not a boolean)."""
    if isinstance(x, bool) or not isinstance(x, numbers.Real):
        return False
    try:
        f = float(x)
    except OverflowError:
        return False
    return math.isfinite(f) and 0.0 < f <= SIZE_MAX


#: the largest size [m] of an obstacle (as the largest coordinate of its centre: beyond, coal's
#: distances are not reliable, and a link deep inside reads as at distance 0)
SIZE_MAX = 1e6

RADIUS = SizeKey("radius", "the radius")
LENGTH = SizeKey("length", "the length along z (of a capsule: between the centres of its caps)")
SIZE = SizeKey("size", "the edge lengths along x, y and z", count=3, entries="x, y, z")

#: The size keys an obstacle shape may take, by name.
SIZE_KEYS: Mapping[str, SizeKey] = MappingProxyType({k.name: k for k in (RADIUS, LENGTH, SIZE)})


@dataclass(frozen=True)
class Shape:
    """An obstacle shape: its size keys, its coal geometry and its viewer geometry.

    Attributes:
        name: The shape's name, as in scenario files (``"sphere"``).
        sizes: The size keys it takes (all required), among :data:`SIZE_KEYS`.
        make_coal: Builds the coal shape, centred at the origin, from the validated sizes.
        make_viewer: Builds the viewer geometry (plain data, see the module docstring) from the
            validated sizes.
        description: One line for documentation.

    Raises:
        ScenarioError: An empty name, or sizes that are not distinct keys of :data:`SIZE_KEYS`
            (the size fields of the obstacle records).
    """

    name: str
    sizes: tuple[SizeKey, ...]
    make_coal: Callable[[Sizes], coal.ShapeBase]
    make_viewer: Callable[[Sizes], dict[str, Any]]
    description: str = ""

    def __post_init__(self) -> None:
        if not self.name or not self.name.isidentifier():
            raise ScenarioError(f"shape name {self.name!r}: expected a word such as 'cone'")
        names = [k.name for k in self.sizes]
        if (
            not names
            or len(set(names)) != len(names)
            or any(SIZE_KEYS.get(k.name) != k for k in self.sizes)
        ):
            raise ScenarioError(
                f"shape {self.name!r}: sizes {names!r}: expected distinct size keys among "
                f"{', '.join(SIZE_KEYS)}"
            )

    @property
    def size_names(self) -> tuple[str, ...]:
        """The names of the size keys it takes, in order."""
        return tuple(k.name for k in self.sizes)

    @property
    def takes(self) -> str:
        """The size keys in words, for messages: ``'radius' and 'length'``."""
        return " and ".join(repr(k.name) for k in self.sizes)

    def size_problem(self, values: Mapping[str, object]) -> str | None:
        """Why ``values`` (size key -> value; None: not given) are not this shape's sizes.

        Returns:
            None if every size key of the shape is valid and no other size key is given, else
            a message naming the key and the rule (``"a sphere needs radius > 0 [m], got
            None"``).
        """
        for key in self.sizes:
            why = key.problem(values.get(key.name))
            if why is not None:
                return f"a {self.name} {why}"
        for name, value in values.items():
            if name not in self.size_names and value is not None:
                return f"{name!r} is not a size of a {self.name}; a {self.name} takes {self.takes}"
        return None

    def sizes_of(self, values: Mapping[str, object]) -> dict[str, SizeValue]:
        """The validated sizes of this shape from ``values`` (size key -> value).

        Raises:
            ScenarioError: The message of :meth:`size_problem`.
        """
        why = self.size_problem(values)
        if why is not None:
            raise ScenarioError(why)
        return {key.name: key.convert(values[key.name]) for key in self.sizes}

    def coal_geometry(self, sizes: Sizes) -> coal.ShapeBase:
        """The coal shape centred at the origin, for validated ``sizes``."""
        return self.make_coal(sizes)

    def viewer_geometry(self, sizes: Sizes) -> dict[str, Any]:
        """The viewer geometry (plain data, see the module docstring), for validated ``sizes``."""
        return self.make_viewer(sizes)

    def half_extent(self, sizes: Sizes) -> tuple[float, float, float]:
        """Half the axis-aligned extent [m] along x, y, z, for validated ``sizes``."""
        return half_extent_of(self.make_viewer(sizes))


#: The kinds of viewer geometry, each with its dimension keys.
VIEWER_KINDS: Mapping[str, tuple[str, ...]] = MappingProxyType(
    {
        "sphere": ("radius",),
        "box": ("size",),
        "cylinder": ("radius_top", "radius_bottom", "height"),
        "capsule": ("radius", "length"),
    }
)


def half_extent_of(geometry: Mapping[str, Any]) -> tuple[float, float, float]:
    """Half the axis-aligned extent [m] of a viewer geometry (see the module docstring).

    Raises:
        ScenarioError: An unknown kind.
    """
    kind = geometry.get("kind")
    if kind == "sphere":
        r = float(geometry["radius"])
        return (r, r, r)
    if kind == "box":
        x, y, z = (0.5 * float(s) for s in geometry["size"])
        return (x, y, z)
    if kind == "cylinder":
        r = max(float(geometry["radius_top"]), float(geometry["radius_bottom"]))
        return (r, r, 0.5 * float(geometry["height"]))
    if kind == "capsule":
        r = float(geometry["radius"])
        return (r, r, 0.5 * float(geometry["length"]) + r)
    raise ScenarioError(f"unknown viewer geometry kind {kind!r}; known: {', '.join(VIEWER_KINDS)}")


def _scalar(sizes: Sizes, key: str) -> float:
    """A validated one-number size."""
    return float(cast(float, sizes[key]))


def _box_size(sizes: Sizes) -> tuple[float, float, float]:
    """A validated box size (x, y, z)."""
    x, y, z = (float(v) for v in cast(tuple[float, ...], sizes["size"]))
    return (x, y, z)


_REGISTRY: dict[str, Shape] = {
    shape.name: shape
    for shape in (
        Shape(
            "sphere",
            (RADIUS,),
            make_coal=lambda s: coal.Sphere(_scalar(s, "radius")),
            make_viewer=lambda s: {"kind": "sphere", "radius": _scalar(s, "radius")},
            description="a ball of the given radius",
        ),
        Shape(
            "cylinder",
            (RADIUS, LENGTH),
            make_coal=lambda s: coal.Cylinder(_scalar(s, "radius"), _scalar(s, "length")),
            make_viewer=lambda s: {
                "kind": "cylinder",
                "radius_top": _scalar(s, "radius"),
                "radius_bottom": _scalar(s, "radius"),
                "height": _scalar(s, "length"),
            },
            description="a cylinder with its axis along world z",
        ),
        Shape(
            "box",
            (SIZE,),
            make_coal=lambda s: coal.Box(*_box_size(s)),
            make_viewer=lambda s: {"kind": "box", "size": _box_size(s)},
            description="an axis-aligned box of the given edge lengths",
        ),
        Shape(
            "capsule",
            (RADIUS, LENGTH),
            make_coal=lambda s: coal.Capsule(_scalar(s, "radius"), _scalar(s, "length")),
            make_viewer=lambda s: {
                "kind": "capsule",
                "radius": _scalar(s, "radius"),
                "length": _scalar(s, "length"),
            },
            description="a cylinder of the given length capped by two half balls, axis along z",
        ),
    )
}

#: The obstacle shapes by name (a read-only view of the registry).
SHAPES: Mapping[str, Shape] = MappingProxyType(_REGISTRY)


def shape_names() -> tuple[str, ...]:
    """The names of the registered shapes, in registry order."""
    return tuple(_REGISTRY)


class _SizeNames(Mapping[str, tuple[str, ...]]):
    """The size keys each shape takes, read from the registry at each lookup."""

    def __getitem__(self, name: str) -> tuple[str, ...]:
        return _REGISTRY[name].size_names

    def __iter__(self) -> Iterator[str]:
        return iter(tuple(_REGISTRY))

    def __len__(self) -> int:
        return len(_REGISTRY)

    def __repr__(self) -> str:
        return repr(dict(self))


#: The size keys each shape takes (all required), e.g. ``SHAPE_SIZES["box"] == ("size",)``.
SHAPE_SIZES: Mapping[str, tuple[str, ...]] = _SizeNames()
