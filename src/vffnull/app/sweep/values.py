"""A swept value three ways: frozen (in the spec), as TOML text (a ``--set`` override), as JSON.

:func:`toml_value` writes a value so that ``vffnull run --set KEY=<text>`` reads back exactly
the same value (floats by their shortest round-trip representation, so to the last bit).
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from types import MappingProxyType
from typing import Any

__all__ = ["cell", "freeze", "thaw", "toml_value"]


def freeze(value: Any) -> Any:
    """A TOML value made immutable: arrays become tuples, tables read-only mappings."""
    if isinstance(value, list | tuple):
        return tuple(freeze(v) for v in value)
    if isinstance(value, Mapping):
        return MappingProxyType({str(k): freeze(v) for k, v in value.items()})
    return value


def thaw(value: Any) -> Any:
    """A frozen value as plain JSON data (lists and dicts)."""
    if isinstance(value, list | tuple):
        return [thaw(v) for v in value]
    if isinstance(value, Mapping):
        return {str(k): thaw(v) for k, v in value.items()}
    return value


def _string(text: str) -> str:
    # a JSON string is a TOML basic string, but for DEL, which TOML wants escaped
    return json.dumps(text, ensure_ascii=False).replace("\x7f", "\\u007f")


def toml_value(value: Any) -> str:
    """The TOML text of a value: a bool, an int, a float, a string, an array or a table.

    Raises:
        TypeError: Any other type.
    """
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, str):
        return _string(value)
    if isinstance(value, list | tuple):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    if isinstance(value, Mapping):
        return (
            "{" + ", ".join(f"{_string(str(k))} = {toml_value(v)}" for k, v in value.items()) + "}"
        )
    raise TypeError(f"not a TOML value: {type(value).__name__}")


def cell(value: Any) -> str:
    """A CSV cell: empty for None, TOML text for booleans, arrays and tables, the string itself
    for strings, the shortest round-trip text for numbers."""
    if value is None:
        return ""
    if isinstance(value, str):
        return value
    return toml_value(value)
