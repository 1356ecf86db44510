"""Overrides: ``KEY=VALUE`` strings with a dotted key path, applied to a scenario dictionary.

The key path is checked against the schema (:mod:`.schema`), so a typo is refused with the valid
keys at that level; the values are validated later, with the rest of the scenario.
"""

from __future__ import annotations

import copy
import re
import tomllib
from collections.abc import Callable, Mapping, Sequence
from typing import Any

from vffnull.errors import ScenarioError
from vffnull.obstacles.names import printable
from vffnull.scenario.checks import found
from vffnull.scenario.schema import ROOT, Map, SchemaNode, Table, Tables, join, valid_keys, where

__all__ = ["apply_overrides", "blame_override"]

_Fail = Callable[[str], ScenarioError]


def _parse_value(text: str, fail: _Fail) -> Any:
    """A TOML value (``v = <text>``), or the text itself if that is not one TOML value."""
    try:
        parsed = tomllib.loads(f"v = {text}")
    except tomllib.TOMLDecodeError as exc:
        if text.lstrip().startswith(("[", "{")):  # (meant as an array or a table: say why not)
            raise fail(
                f"the value {printable(text)!r} is not a TOML array or inline table "
                f"({printable(str(exc))}); write it as [0.1, 0.2] or {{ rate = 20 }}"
            ) from None
        return text
    except RecursionError:
        raise fail("the value's arrays or inline tables are nested too deep to read") from None
    except ValueError:  # Python refuses integers of more than 4300 digits
        raise fail("the value holds an integer too long to read (thousands of digits)") from None
    if list(parsed) != ["v"]:
        return text
    return parsed["v"]


def _index(part: str, container: object, path: str, fail: _Fail) -> int:
    if not isinstance(container, list):
        raise fail(f"'{path}' is not an array here ({found(container)}); cannot index it")
    if not re.fullmatch(r"\d+", part):
        raise fail(f"'{path}' is an array: expected an integer index after it, found {part!r}")
    i = int(part) if len(part) <= 18 else len(container)  # no int() of thousands of digits
    if i >= len(container):
        valid = f"0 to {len(container) - 1}" if container else "none, the array is empty"
        raise fail(
            f"index {part if len(part) <= 18 else part[:15] + '...'} out of range for '{path}' "
            f"({len(container)} entries; valid: {valid})"
        )
    return i


def _set(data: dict[str, Any], parts: list[str], value: Any, fail: _Fail) -> None:
    """Set ``value`` at the key path ``parts`` of ``data``, checked against the schema."""
    node: SchemaNode = ROOT
    container: Any = data
    path = ""
    for depth, part in enumerate(parts):
        last = depth == len(parts) - 1
        if isinstance(node, Table):
            if part not in node.keys:
                raise fail(
                    f"unknown key '{join(path, part)}'; valid keys {where(path)}: "
                    f"{valid_keys(node)}"
                )
            child = node.keys[part]
            if not isinstance(container, dict):
                raise fail(f"'{path}' is not a table here ({found(container)})")
            if last:
                container[part] = value
                return
            if part not in container:
                if isinstance(child, Table | Map):
                    container[part] = {}
                elif isinstance(child, Tables):
                    raise fail(
                        f"'{join(path, part)}' has no entries; index {parts[depth + 1]} is "
                        "out of range"
                    )
                else:
                    raise fail(
                        f"'{join(path, part)}' is not set in the scenario; set it whole "
                        f"('{join(path, part)}=[...]') before setting one entry"
                    )
            node, container, path = child, container[part], join(path, part)
        elif isinstance(node, Tables):
            i = _index(part, container, path, fail)
            if last:
                container[i] = value
                return
            node, container, path = node.item, container[i], f"{path}.{i}"
        elif isinstance(node, Map):
            if not isinstance(container, dict):
                raise fail(f"'{path}' is not a table here ({found(container)})")
            if not last:
                raise fail(f"'{join(path, part)}' is a value; it has no keys under it")
            container[part] = value
            return
        else:  # a value
            if not node.indexable or not isinstance(container, list):
                raise fail(f"'{path}' is a value, not a table or an array; it has no key {part!r}")
            i = _index(part, container, path, fail)
            if not last:
                raise fail(f"'{path}.{i}' is a value; it has no keys under it")
            container[i] = value
            return


def apply_overrides(
    data: Mapping[str, Any], overrides: Sequence[str], *, source: str = "<overrides>"
) -> dict[str, Any]:
    """Apply ``KEY=VALUE`` overrides to a scenario dictionary (not modified; a copy is returned).

    ``KEY`` is a dotted key path (``field.gamma``, ``robot.q0``); an integer part indexes an
    array (``obstacles.0.radius``, ``robot.q0.2``). ``VALUE`` is parsed as a TOML value
    (``0.3``, ``[0, 1, 0, 0]``, ``true``, ``"text"``, ``["3.2", "1.8 + 0.1*sin(t)"]``) or, if
    it is not one, taken as a plain string (``robot.tip=panda_hand``). A key that the schema
    allows but the scenario leaves out may be set (``field.f_max=50``); missing tables on the
    way are created.

    Args:
        data: The scenario dictionary.
        overrides: The ``KEY=VALUE`` strings, applied in order.
        source: The scenario file, for messages.

    Returns:
        The overridden copy of ``data``.

    Raises:
        ScenarioError: An override without ``=``, an empty key, a key path that does not exist
            in the scenario schema (the message lists the valid keys at that level), an index
            out of range, or a value nested too deep or holding an integer too long to read.
            The values themselves are validated later by :func:`scenario_from_dict`.
    """
    out: dict[str, Any] = copy.deepcopy(dict(data))
    for override in overrides:

        def fail(message: str, override: str = override) -> ScenarioError:
            return ScenarioError(printable(f"{source}: override {_shown(override)!r}: {message}"))

        if not isinstance(override, str) or "=" not in override:
            raise fail("expected KEY=VALUE (such as 'field.gamma=0'), found no '='")
        key, _, text = override.partition("=")
        parts = _key_parts(override)
        if not key.strip() or any(not p for p in parts):
            raise fail(f"expected a dotted key path before '=', found {key.strip()!r}")
        _set(out, parts, _parse_value(text.strip(), fail), fail)
    return out


def blame_override(message: str, overrides: Sequence[str], source: str) -> str | None:
    """The validation error ``message`` (``"<source>: <key path>: ..."``) told as the
    override's when an override set that key path or a table holding it (the value is the
    command line's, not the file's); None when no override did.

    The last override of the key wins, as :func:`apply_overrides` applies them in order.
    """
    prefix = printable(f"{source}: ")
    if not message.startswith(prefix):
        return None
    rest = message[len(prefix) :]
    path = re.sub(r"\[(\d+)\]", r".\1", rest.split(": ", 1)[0])
    for override in reversed(overrides):
        if not isinstance(override, str) or "=" not in override:
            continue
        key = ".".join(_key_parts(override))
        if key and (path == key or path.startswith(key + ".")):
            return printable(f"{source}: override {_shown(override)!r}: {rest}")
    return None


def _key_parts(override: str) -> list[str]:
    """The parts of an override's dotted key path, each stripped (``"a. b=1"``: a, b)."""
    return [p.strip() for p in override.partition("=")[0].strip().split(".")]


def _shown(override: object) -> object:
    """An override as messages quote it: cut to 150 characters beyond 200."""
    long = isinstance(override, str) and len(override) > 200
    return override[:150] + "..." if long else override  # type: ignore[index]
