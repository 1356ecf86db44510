"""Build a :class:`~.specs.Scenario` from a dictionary or a TOML file.

:func:`scenario_from_dict` validates the tables in order (each with what it needs of the earlier
ones); :func:`load_scenario` reads the file, applies the overrides and validates the result, so
overrides are validated like the file itself.
"""

from __future__ import annotations

import copy
import re
import tomllib
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from vffnull.errors import ScenarioError
from vffnull.scenario import obstacle_table, sections
from vffnull.scenario.checks import Checker, found
from vffnull.scenario.overrides import apply_overrides
from vffnull.scenario.schema import ROOT
from vffnull.scenario.specs import Scenario

__all__ = ["load_scenario", "scenario_from_dict"]

_NAME_RE = re.compile(r"[A-Za-z0-9][A-Za-z0-9._-]{0,99}")
_LINE_RE = re.compile(r"\(at line (\d+), column (\d+)\)")


def scenario_from_dict(
    data: Mapping[str, Any], *, base_dir: Path, source: str = "<dict>"
) -> Scenario:
    """Validate a scenario dictionary (a parsed TOML file, after overrides).

    Args:
        data: The scenario as nested dictionaries and lists.
        base_dir: The folder relative paths (``robot.urdf``) are resolved against.
        source: Where the data came from, for messages and :attr:`Scenario.source`.

    Returns:
        The validated scenario.

    Raises:
        ScenarioError: A missing, unknown or invalid key; the message names ``source`` and the
            key path.
        ExpressionError: An expression string that is not an allowed function of ``t``.
    """
    c = Checker(source)
    base_dir = Path(base_dir)
    d = c.table(data, "", ROOT)
    name = d["name"]
    if not isinstance(name, str) or not _NAME_RE.fullmatch(name):
        raise c.fail(
            "name",
            "expected a safe directory name (1 to 100 letters, digits, '.', '_' or '-', "
            f"starting with a letter or a digit), {found(name)}",
        )
    description = d.get("description", "")
    if not isinstance(description, str):
        raise c.fail("description", f"expected a string, {found(description)}")
    duration = c.number(d["duration"], "duration", minimum=0.0, strict=True)
    robot, raw_robot = sections.robot(c, d["robot"], base_dir)
    reference, raw_reference = sections.reference(c, d["reference"], robot, duration)
    controller, raw_controller = sections.controller(c, d["controller"], robot.m)
    field, raw_field = sections.field(c, d["field"])
    obstacles, raw_obstacles = obstacle_table.obstacles(c, d.get("obstacles", []), duration)
    external_force = None
    raw: dict[str, Any] = {
        "name": name,
        "description": description,
        "duration": duration,
        "robot": raw_robot,
        "reference": raw_reference,
        "controller": raw_controller,
        "field": raw_field,
        "obstacles": raw_obstacles,
    }
    if "external_force" in d:
        external_force, raw["external_force"] = sections.external_force(
            c, d["external_force"], duration
        )
    sim, raw["sim"] = sections.sim(c, d.get("sim", {}), controller.rate_hz)
    metrics, raw["metrics"] = sections.metrics(c, d.get("metrics", {}))
    return Scenario(
        name=name,
        description=description,
        duration=duration,
        robot=robot,
        reference=reference,
        controller=controller,
        field=field,
        obstacles=obstacles,
        external_force=external_force,
        sim=sim,
        metrics=metrics,
        raw=copy.deepcopy(raw),
        source=source,
        base_dir=base_dir,
    )


def load_scenario(path: str | Path, overrides: Sequence[str] = ()) -> Scenario:
    """Read, override and validate a scenario file.

    Args:
        path: The TOML scenario file.
        overrides: ``KEY=VALUE`` overrides, see :func:`~.overrides.apply_overrides`.

    Returns:
        The validated scenario; relative paths in it are resolved against the file's folder.

    Raises:
        ScenarioError: A file that cannot be read, a TOML syntax error (the message gives the
            line), or any error of :func:`~.overrides.apply_overrides` and
            :func:`scenario_from_dict`.
    """
    file = Path(path)
    source = str(file)
    try:
        text = file.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ScenarioError(f"{source}: scenario file not found") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ScenarioError(f"{source}: cannot read the scenario file: {exc}") from exc
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        match = _LINE_RE.search(str(exc))
        where = f"line {match.group(1)}, column {match.group(2)}" if match else "unknown line"
        message = _LINE_RE.sub("", str(exc)).strip()
        raise ScenarioError(f"{source}: TOML syntax error at {where}: {message}") from exc
    data = apply_overrides(data, overrides, source=source)
    return scenario_from_dict(data, base_dir=file.resolve().parent, source=source)
