"""Value checks of a scenario, whose errors name the source, the key path and what was found.

Every check returns the value in its validated form (a float, a tuple, a
:class:`~vffnull.obstacles.trajectory.Trajectory`) or raises a
:class:`~vffnull.errors.ScenarioError`
``"<source>: <key path>: expected ..., found <value> (<TOML type>)"``.
"""

from __future__ import annotations

import math
import os
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any, cast

from vffnull.errors import ScenarioError
from vffnull.obstacles.names import NAME_RULE, name_problem, printable
from vffnull.obstacles.trajectory import Trajectory
from vffnull.scenario.gains import Gain
from vffnull.scenario.schema import Table, join, valid_keys, where

__all__ = ["Checker", "found", "package_folders", "short"]


def _type_name(value: object) -> str:
    """The TOML name of a value's type."""
    if isinstance(value, bool):
        return "boolean"
    if isinstance(value, int):
        return "integer"
    if isinstance(value, float):
        return "float"
    if isinstance(value, str):
        return "string"
    if isinstance(value, list | tuple):
        return "array"
    if isinstance(value, Mapping):
        return "table"
    return type(value).__name__


def short(value: object) -> str:
    """``repr(value)``, cut to 80 characters (an integer too long to print: its digit count)."""
    if isinstance(value, int) and value.bit_length() > 256:
        digits = int(value.bit_length() * math.log10(2)) + 1
        return f"<an integer of about {digits} digits>"
    try:
        text = repr(value)
    except ValueError:  # an array holding an integer too long to print
        return f"<{type(value).__name__} holding an integer too long to print>"
    return text if len(text) <= 80 else text[:77] + "..."


def found(value: object) -> str:
    """``found <value> (<TOML type>)``, the end of a message."""
    return f"found {short(value)} ({_type_name(value)})"


def _is_number(value: object) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


class Checker:
    """Value checks whose errors name the source and the key path."""

    def __init__(self, source: str) -> None:
        self.source = source

    def fail(self, path: str, message: str) -> ScenarioError:
        """A :class:`ScenarioError` ``"<source>: <path>: <message>"`` (to raise).

        Control characters (of keys or values written into the message) are escaped, so the
        message is one safe terminal line.
        """
        text = f"{self.source}: {path}: {message}" if path else f"{self.source}: {message}"
        return ScenarioError(printable(text))

    def table(self, value: object, path: str, schema: Table) -> dict[str, Any]:
        """A table with no unknown keys and every required key."""
        if not isinstance(value, Mapping):
            raise self.fail(path, f"expected a table, {found(value)}")
        unknown = [k for k in value if k not in schema.keys]
        if unknown:
            key = str(unknown[0])
            raise self.fail(
                join(path, key),
                f"unknown key {key!r} {where(path)}; valid keys: {valid_keys(schema)}",
            )
        for key in sorted(schema.keys, key=str.lower):
            if key in schema.required and key not in value:
                raise self.fail(join(path, key), f"missing required key {key!r} {where(path)}")
        return dict(value)

    def string(self, value: object, path: str, *, choices: Sequence[str] = ()) -> str:
        """A non-empty string, one of ``choices`` if given."""
        if choices:
            valid = "one of " + ", ".join(repr(c) for c in choices)
            if not isinstance(value, str) or value not in choices:
                raise self.fail(path, f"expected {valid}, {found(value)}")
            return value
        if not isinstance(value, str) or not value.strip():
            raise self.fail(path, f"expected a non-empty string, {found(value)}")
        return value

    def folders(self, value: object, path: str, base_dir: Path) -> list[tuple[str, Path]]:
        """An array of existing folders, each as written and resolved against ``base_dir``."""
        if not isinstance(value, list):
            raise self.fail(path, f"expected an array of folder names, {found(value)}")
        out = []
        for k, item in enumerate(value):
            text = self.string(item, f"{path}[{k}]")
            folder = (base_dir / Path(text).expanduser()).resolve()
            if not folder.is_dir():
                raise self.fail(
                    f"{path}[{k}]",
                    f"folder not found: {text!r} (resolved against the scenario's folder to "
                    f"{str(folder)!r})",
                )
            out.append((text, folder))
        return out

    def boolean(self, value: object, path: str) -> bool:
        """``true`` or ``false``."""
        if not isinstance(value, bool):
            raise self.fail(path, f"expected true or false, {found(value)}")
        return value

    def number(
        self,
        value: object,
        path: str,
        *,
        minimum: float | None = None,
        strict: bool = False,
        maximum: float | None = None,
        maximum_text: str | None = None,
        inclusive_maximum: bool = False,
    ) -> float:
        """A finite number (an integer or a float, not a boolean) within bounds.

        Args:
            value: The value to check.
            path: The key path, for messages.
            minimum: The lower bound, or None.
            strict: Whether the lower bound is excluded.
            maximum: The upper bound, or None.
            maximum_text: How to name the upper bound in messages (default: its value).
            inclusive_maximum: Whether the upper bound is allowed (default: excluded).
        """
        if _is_number(value):
            try:
                x = float(cast(float, value))
            except OverflowError:  # an integer too large for a float
                x = math.inf
            above = minimum is None or x > minimum or (x == minimum and not strict)
            below = maximum is None or x < maximum or (x == maximum and inclusive_maximum)
            if math.isfinite(x) and above and below:
                return x
        bound = ""
        if minimum is not None:
            bound = f" {'>' if strict else '>='} {minimum:g}"
        if maximum is not None:
            top = maximum_text or format(maximum, "g")
            bound += f"{' and' if bound else ''} {'<=' if inclusive_maximum else '<'} {top}"
        raise self.fail(path, f"expected a finite number{bound}, {found(value)}")

    def integer(self, value: object, path: str, *, minimum: int, maximum: int) -> int:
        """An integer in [``minimum``, ``maximum``]."""
        if not isinstance(value, int) or isinstance(value, bool) or not minimum <= value <= maximum:
            raise self.fail(
                path, f"expected an integer >= {minimum} and <= {maximum}, {found(value)}"
            )
        return value

    def name(self, value: object, path: str) -> str:
        """A name (of an obstacle), see :data:`~vffnull.obstacles.names.NAME_RULE`."""
        why = name_problem(value)
        if why is not None:
            raise self.fail(path, f"expected a name of {NAME_RULE}; {why}: {found(value)}")
        return cast(str, value)

    def length(self, value: Sequence[object], path: str, length: int, length_text: str) -> None:
        """Refuse an array that has not ``length`` entries (``length_text`` says which)."""
        if len(value) != length:
            why = f" ({length_text})" if length_text else ""
            raise self.fail(
                path, f"expected {length} entries{why}, found {len(value)}: {short(value)}"
            )

    def numbers(
        self,
        value: object,
        path: str,
        *,
        length: int | None = None,
        length_text: str = "",
        minimum: float | None = None,
        strict: bool = False,
        maximum: float | None = None,
        inclusive_maximum: bool = False,
    ) -> tuple[float, ...]:
        """A non-empty array of finite numbers, of a given length if ``length`` is set."""
        if not isinstance(value, list | tuple):
            raise self.fail(path, f"expected an array of numbers, {found(value)}")
        if not value:
            raise self.fail(path, "expected a non-empty array of numbers, found []")
        if length is not None:
            self.length(value, path, length, length_text)
        return tuple(
            self.number(
                item,
                f"{path}[{i}]",
                minimum=minimum,
                strict=strict,
                maximum=maximum,
                inclusive_maximum=inclusive_maximum,
            )
            for i, item in enumerate(value)
        )

    def gain(
        self, value: object, path: str, *, strict: bool, length: int | None = None, what: str = ""
    ) -> Gain:
        """A gain: a scalar or an array (of ``length`` entries if set), entries > 0 or >= 0."""
        sign = "> 0" if strict else ">= 0"
        if isinstance(value, list | tuple):
            return self.numbers(
                value, path, length=length, length_text=what, minimum=0.0, strict=strict
            )
        if not _is_number(value):
            count = f" ({length} entries: {what})" if length is not None else ""
            raise self.fail(
                path,
                f"expected a number {sign} or an array of such numbers{count}, {found(value)}",
            )
        return self.number(value, path, minimum=0.0, strict=strict)

    def trajectory(
        self,
        value: object,
        path: str,
        *,
        length: int,
        length_text: str,
    ) -> Trajectory:
        """A trajectory of time: an array of numbers or expression strings of ``t``.

        Only compiled here: it is evaluated over the whole run once the control rate is known
        (:func:`~vffnull.scenario.limits.check_expressions`). The trajectory knows the file
        and the key path of each entry, and names them in its errors.
        """
        if not isinstance(value, list | tuple):
            raise self.fail(
                path,
                f"expected an array of {length} numbers or expression strings of t "
                f"({length_text}), {found(value)}",
            )
        self.length(value, path, length, length_text)
        return Trajectory.from_spec(list(value), path, self.source)


def package_folders(
    folders: Iterable[str | os.PathLike[str]], flag: str = "--package-dir"
) -> tuple[Path, ...]:
    """The ``--package-dir`` folders as absolute paths, relative ones resolved against the
    current folder (a scenario, a survey row keeps them so: they rerun from any folder).

    Raises:
        ScenarioError: A value that is not an existing folder, naming it and where it
            resolved.
    """
    out = []
    for folder in folders:
        path = Path(folder).expanduser().resolve()
        if not path.is_dir():
            what = "is not a folder" if path.exists() else "no such folder"
            raise ScenarioError(f"{flag} {os.fspath(folder)!r}: {what} (resolved to {str(path)!r})")
        out.append(path)
    return tuple(out)
