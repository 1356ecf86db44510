"""The sweep file: one scenario, an optional duration, a ``[grid]`` and a ``[random]`` table.

Example::

    scenario = "paper_case1.toml"      # relative to this file, or a shipped scenario's name
    duration = 4.0                      # optional: overrides the scenario's [s]
    [grid]                              # the cartesian product of these overrides
    "field.gamma" = [0.02, 0.05, 0.1]
    "obstacles.0.radius" = [0.15, 0.2]
    [random]                            # optional: samples drawn on top of each grid point
    samples = 20
    seed = 1
    "field.eta0" = { uniform = [0.5, 1.0] }
    "robot.q0" = { normal = [[0.785, 0, -1.571, 0], 0.05] }

The keys are the dotted paths that ``vffnull run --set`` accepts (quoted, or as TOML dotted keys
``field.gamma = [...]``). This module checks the file's own structure; whether each key and
value fits the scenario is checked by :mod:`.checks` before any run starts.
"""

from __future__ import annotations

import datetime
import hashlib
import logging
import math
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from vffnull.app.sweep.distributions import Distribution, Normal, Uniform
from vffnull.app.sweep.values import freeze, thaw
from vffnull.errors import VffnullError
from vffnull.obstacles.names import printable
from vffnull.resources import find_scenario_file, shipped_scenarios_folder
from vffnull.scenario import MAX_FILE_BYTES

__all__ = [
    "MAX_RUNS",
    "SweepError",
    "SweepSpec",
    "canonical_key",
    "load_sweep",
    "shipped_scenarios",
]

#: the most runs a sweep may expand to
MAX_RUNS = 100_000
_TOP_KEYS = ("scenario", "duration", "grid", "random")
_RANDOM_KEYS = ("samples", "seed")


class SweepError(VffnullError):
    """A sweep file, a sweep's key or value, or an output folder that cannot make a sweep."""


@dataclass(frozen=True)
class SweepSpec:
    """A parsed and structurally checked sweep file.

    Attributes:
        source: The sweep file, as given.
        scenario: The ``scenario`` entry, as written.
        scenario_path: The scenario file it resolves to (absolute).
        scenario_sha256: SHA-256 of that file's bytes (a changed scenario is a changed sweep).
        duration: The ``duration`` entry [s], or None (the scenario's).
        grid: ``(key, values)`` of ``[grid]``, in file order; values are frozen TOML values.
        samples: ``[random] samples``, 0 without ``[random]``.
        seed: ``[random] seed`` (0 when left out), or None without ``[random]``.
        random: ``(key, distribution)`` of ``[random]``, in file order.
    """

    source: str
    scenario: str
    scenario_path: Path
    scenario_sha256: str
    duration: float | None
    grid: tuple[tuple[str, tuple[Any, ...]], ...]
    samples: int
    seed: int | None
    random: tuple[tuple[str, Distribution], ...]

    @property
    def keys(self) -> tuple[str, ...]:
        """The swept keys: the grid's, then the random ones."""
        return tuple(k for k, _ in self.grid) + tuple(k for k, _ in self.random)

    @property
    def n_runs(self) -> int:
        """How many runs the sweep expands to."""
        n = math.prod(len(v) for _, v in self.grid)
        return n * self.samples if self.random else n

    def as_dict(self) -> dict[str, Any]:
        """The spec as JSON-ready data (what ``sweep.json`` records and a resume compares)."""
        out: dict[str, Any] = {
            "scenario": self.scenario,
            "scenario_sha256": self.scenario_sha256,
            "duration": self.duration,
            "grid": {k: [thaw(v) for v in values] for k, values in self.grid},
        }
        if self.random:
            out["random"] = {"samples": self.samples, "seed": self.seed} | {
                k: d.as_dict() for k, d in self.random
            }
        return out


def shipped_scenarios() -> Path | None:
    """The folder of the shipped scenarios (:mod:`vffnull.resources`), or None if missing."""
    try:
        return shipped_scenarios_folder()
    except VffnullError:
        return None


def _fail(source: str, where: str, message: str) -> SweepError:
    return SweepError(
        printable(f"{source}: {where}: {message}" if where else f"{source}: {message}")
    )


def _resolve_scenario(source: str, name: Any, folder: Path) -> Path:
    if not isinstance(name, str) or not name.strip():
        raise _fail(
            source, "scenario", f"expected a file name or a shipped scenario's name, found {name!r}"
        )
    candidates = [folder / name, folder / f"{name}.toml"]
    shipped = shipped_scenarios()
    if shipped is not None and "/" not in name and "\\" not in name:
        candidates += [shipped / name, shipped / f"{name}.toml"]
    for path in candidates:
        if path.is_file():
            return path.resolve()
    names = sorted(
        p.stem
        for p in (shipped.glob("*.toml") if shipped else [])
        if not p.stem.startswith("sweep")
    )
    shown = f" (shipped: {', '.join(names)})" if names else ""
    raise _fail(
        source,
        "scenario",
        f"{name!r} is neither a file beside the sweep file nor a shipped scenario{shown}",
    )


def _flatten(
    table: Mapping[str, Any], prefix: str, is_leaf: Any, out: list[tuple[str, Any]]
) -> None:
    for key, value in table.items():
        path = f"{prefix}.{key.strip()}" if prefix else key.strip()
        if isinstance(value, Mapping) and not is_leaf(value):
            _flatten(value, path, is_leaf, out)
        else:
            out.append((path, value))


def _check_value(source: str, where: str, value: Any, depth: int = 0) -> None:
    if isinstance(value, datetime.date | datetime.time):
        raise _fail(source, where, "dates and times are not scenario values")
    if isinstance(value, float) and not math.isfinite(value):
        raise _fail(source, where, f"expected a finite number, found {value}")
    if isinstance(value, list):
        for v in value:
            _check_value(source, where, v, depth + 1)
    if isinstance(value, Mapping):
        for v in value.values():
            _check_value(source, where, v, depth + 1)


def _grid(source: str, table: Any) -> tuple[tuple[str, tuple[Any, ...]], ...]:
    if not isinstance(table, Mapping):
        raise _fail(source, "grid", "expected a table of KEY = [values]")
    items: list[tuple[str, Any]] = []
    _flatten(table, "", lambda _: False, items)
    out = []
    for key, values in items:
        where = f"[grid] {key}"
        if not isinstance(values, list) or not values:
            raise _fail(source, where, f"expected a non-empty array of values, found {values!r}")
        _check_value(source, where, values)
        out.append((key, tuple(freeze(v) for v in values)))
    return tuple(out)


def _int(source: str, where: str, value: Any, low: int, high: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
        raise _fail(source, where, f"expected an integer from {low} to {high:,}, found {value!r}")
    return value


def _random(source: str, table: Any) -> tuple[int, int, tuple[tuple[str, Distribution], ...]]:
    if not isinstance(table, Mapping):
        raise _fail(source, "random", "expected a table: samples, seed and KEY = {uniform|normal}")
    if "samples" not in table:
        raise _fail(source, "[random] samples", "missing: how many samples to draw")
    samples = _int(source, "[random] samples", table["samples"], 1, MAX_RUNS)
    seed = _int(source, "[random] seed", table.get("seed", 0), 0, 2**63 - 1)
    items: list[tuple[str, Any]] = []
    rest = {k: v for k, v in table.items() if k not in _RANDOM_KEYS}
    _flatten(rest, "", lambda t: bool(set(t) & {"uniform", "normal"}), items)
    if not items:
        raise _fail(
            source,
            "random",
            "no key to draw: add KEY = { uniform = [low, high] } or KEY = { normal = [mean, std] }",
        )
    out: list[tuple[str, Distribution]] = []
    for key, value in items:
        where = f"[random] {key}"
        if not isinstance(value, Mapping) or len(value) != 1:
            raise _fail(
                source,
                where,
                "expected one table { uniform = [low, high] } or "
                f"{{ normal = [mean, std] }}, found {value!r}",
            )
        kind, args = next(iter(value.items()))
        try:
            dist = Uniform.parse(args) if kind == "uniform" else Normal.parse(args)
        except ValueError as exc:
            raise _fail(source, f"{where}.{kind}", str(exc)) from None
        out.append((key, dist))
    return samples, seed, tuple(out)


def canonical_key(key: str) -> str:
    """The key as ``--set`` reads it: each part stripped, an index without leading zeros
    (``"field. gamma"`` and ``"obstacles.00.radius"`` name ``field.gamma`` and
    ``obstacles.0.radius``)."""
    parts = [p.strip() for p in key.split(".")]
    return ".".join(str(int(p)) if p.isdigit() and len(p) <= 18 else p for p in parts)


def _check_keys(source: str, keys: list[str]) -> None:
    seen: dict[str, str] = {}
    for key in keys:
        parts = key.split(".")
        if not key or any(not p.strip() for p in parts) or "=" in key:
            raise _fail(source, key or "''", "expected a dotted key path such as field.gamma")
        same = canonical_key(key)
        if same in seen:
            written = "" if seen[same] == key else f" (as {seen[same]!r} and {key!r})"
            raise _fail(
                source, key, f"swept twice{written} (in [grid] and [random], or written twice)"
            )
        seen[same] = key
    for key in keys:
        for other in keys:
            if other != key and canonical_key(other).startswith(canonical_key(key) + "."):
                raise _fail(source, other, f"inside {key}, which is swept too")


def load_sweep(path: str | Path) -> SweepSpec:
    """Read and check a sweep file's structure.

    Args:
        path: The sweep TOML file, or the name of a shipped sweep (``"sweep_case1"``) when no
            file of that name exists.

    Raises:
        SweepError: A file that cannot be read or parsed, an unknown top-level key, a scenario
            that cannot be found, a ``[grid]`` entry that is not a non-empty array, a
            ``[random]`` table without ``samples`` or with a bad distribution, a key swept
            twice, no key at all, or more than :data:`MAX_RUNS` runs. The message names the
            file and the key.
    """
    file, note = find_scenario_file(path)
    if note is not None:
        logging.getLogger("vffnull.sweep").warning("%s", note)
    source = printable(str(file))
    try:
        if not file.is_file():
            raise SweepError(f"{source}: sweep file not found (or not a regular file)")
        with file.open("rb") as fh:
            content = fh.read(MAX_FILE_BYTES + 1)
        if len(content) > MAX_FILE_BYTES:
            raise SweepError(f"{source}: the sweep file is larger than {MAX_FILE_BYTES:,} bytes")
        data = tomllib.loads(content.decode("utf-8"))
    except (OSError, UnicodeDecodeError) as exc:
        raise SweepError(f"{source}: cannot read the sweep file: {printable(str(exc))}") from None
    except (tomllib.TOMLDecodeError, RecursionError, ValueError) as exc:
        raise SweepError(f"{source}: TOML syntax error: {printable(str(exc))}") from None
    unknown = [k for k in data if k not in _TOP_KEYS]
    if unknown:
        raise _fail(source, unknown[0], f"unknown key; valid keys: {', '.join(_TOP_KEYS)}")
    if "scenario" not in data:
        raise _fail(source, "scenario", "missing: the scenario file to sweep")
    scenario_path = _resolve_scenario(source, data["scenario"], file.resolve().parent)
    duration = data.get("duration")
    if duration is not None and (
        isinstance(duration, bool)
        or not isinstance(duration, int | float)
        or not math.isfinite(duration)
        or duration <= 0
    ):
        raise _fail(source, "duration", f"expected a number > 0 [s], found {duration!r}")
    grid = _grid(source, data.get("grid", {}))
    samples, seed, random = (
        (0, None, ()) if "random" not in data else _random(source, data["random"])
    )
    keys = [k for k, _ in grid] + [k for k, _ in random]
    if not keys:
        raise _fail(source, "grid", "nothing to sweep: give a [grid] or a [random] table")
    _check_keys(source, keys)
    if duration is not None and "duration" in keys:
        raise _fail(
            source,
            "duration",
            "both swept and set by the sweep file's own duration, which would win over every "
            "swept value; remove one of them",
        )
    spec = SweepSpec(
        source=str(file),
        scenario=data["scenario"],
        scenario_path=scenario_path,
        scenario_sha256=hashlib.sha256(scenario_path.read_bytes()).hexdigest(),
        duration=float(duration) if duration is not None else None,
        grid=grid,
        samples=samples,
        seed=seed,
        random=random,
    )
    if spec.n_runs > MAX_RUNS:
        raise _fail(source, "grid", f"{spec.n_runs:,} runs; at most {MAX_RUNS:,} are allowed")
    return spec
