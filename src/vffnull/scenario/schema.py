"""The schema of a scenario file: its tables, their keys, which are required, which are arrays.

The schema names the valid keys in unknown-key errors and tells an override (``KEY=VALUE``) which
key paths exist and which may be indexed. The obstacle shapes and the size keys each takes come
from the shape registry (:mod:`vffnull.obstacles.shapes`): :data:`SHAPE_SIZES` is its view, and
an obstacle table's keys are its size keys with ``name``, ``shape``, ``position`` and ``color``.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping

from vffnull.obstacles.shapes import SHAPE_SIZES, SIZE_KEYS

__all__ = [
    "CONTROLLER",
    "EXTERNAL_FORCE",
    "FIELD",
    "JOINT_LIMITS",
    "METRICS",
    "OBSTACLE",
    "REFERENCE",
    "ROBOT",
    "ROOT",
    "SHAPE_SIZES",
    "SIM",
    "SIZE_KEYS",
    "XYZ",
    "Map",
    "SchemaNode",
    "Table",
    "Tables",
    "Value",
    "join",
    "valid_keys",
    "where",
]

#: The length text of a vector of the world frame.
XYZ = "x, y, z"


@dataclasses.dataclass(frozen=True)
class Value:
    """A leaf; ``indexable`` when it may be a list (an override may set one entry)."""

    indexable: bool = False


@dataclasses.dataclass(frozen=True)
class Map:
    """A table with free keys (joint names), each mapped to a value."""


@dataclasses.dataclass(frozen=True)
class Table:
    """A table with a fixed set of keys."""

    keys: Mapping[str, SchemaNode]
    required: frozenset[str] = frozenset()


@dataclasses.dataclass(frozen=True)
class Tables:
    """An array of tables (``[[obstacles]]``)."""

    item: Table


SchemaNode = Value | Map | Table | Tables

_V = Value()
_L = Value(indexable=True)

ROBOT = Table(
    {
        "urdf": _V,
        "example_robot": _V,
        "tip": _V,
        "task": _V,
        "q0": _L,
        "q_rest": _L,
        "locked": Map(),
        "gravity": _L,
        "singularity": _V,
        "package_dirs": _L,
    },
    frozenset({"tip", "task", "q0"}),
)
REFERENCE = Table({"position": _L}, frozenset({"position"}))
CONTROLLER = Table(
    {
        "rate_hz": _V,
        "Ks": _L,
        "Kp": _L,
        "K_theta": _L,
        "Kv": _L,
        "law": _V,
        "check_gains": _V,
        "torque_limit": _L,
    },
    frozenset({"Ks", "Kp", "K_theta", "Kv"}),
)
JOINT_LIMITS = Table({"enabled": _V, "margin": _V, "gain": _V})
FIELD = Table(
    {
        "enabled": _V,
        "gamma": _V,
        "eta0": _V,
        "eta_min": _V,
        "f_max": _V,
        "exact_gradient": _V,
        "meshes": _V,
        "geometry": _V,
    },
    frozenset({"gamma", "eta0", "eta_min"}),
)
OBSTACLE = Table(
    {
        "name": _V,
        "shape": _V,
        **{key.name: (_L if key.count > 1 else _V) for key in SIZE_KEYS.values()},
        "position": _L,
        "color": _L,
    },
    frozenset({"name", "shape", "position"}),
)
EXTERNAL_FORCE = Table({"force": _L, "measured": _V}, frozenset({"force"}))
SIM = Table({"dt": _V, "log_every": _V, "joint_dynamics": _V, "plant": _V})
METRICS = Table({"settle_time": _V})
ROOT = Table(
    {
        "name": _V,
        "description": _V,
        "duration": _V,
        "robot": ROBOT,
        "reference": REFERENCE,
        "controller": CONTROLLER,
        "field": FIELD,
        "obstacles": Tables(OBSTACLE),
        "external_force": EXTERNAL_FORCE,
        "joint_limits": JOINT_LIMITS,
        "sim": SIM,
        "metrics": METRICS,
    },
    frozenset({"name", "duration", "robot", "reference", "controller", "field"}),
)


def where(path: str) -> str:
    """``in [robot]``-style wording of a table path, for messages."""
    if not path:
        return "at the top level"
    return f"in {path}" if path.endswith("]") else f"in [{path}]"


def join(path: str, key: str) -> str:
    """The key path of ``key`` under the table path ``path``."""
    return f"{path}.{key}" if path else key


def valid_keys(table: Table) -> str:
    """The keys of ``table`` in alphabetical order, for messages."""
    return ", ".join(sorted(table.keys, key=str.lower))
