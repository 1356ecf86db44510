"""Build a :class:`~.specs.Scenario` from a dictionary or a TOML file.

:func:`scenario_from_dict` validates the tables in order (each with what it needs of the earlier
ones), then checks the run's bounds and samples its expressions over the whole run
(:mod:`.limits`); :func:`load_scenario` reads the file (at most
:data:`~.limits.MAX_FILE_BYTES`), applies the overrides and validates the result, so overrides
are validated like the file itself.
"""

from __future__ import annotations

import copy
import logging
import os
import re
import tomllib
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from vffnull.errors import ScenarioError
from vffnull.obstacles.names import printable
from vffnull.resources import find_scenario_file, unknown_scenario_hint
from vffnull.scenario import limits, obstacle_table, sections
from vffnull.scenario.checks import Checker, found
from vffnull.scenario.overrides import apply_overrides, blame_override
from vffnull.scenario.schema import ROOT
from vffnull.scenario.specs import Scenario

__all__ = ["load_scenario", "scenario_from_dict"]

_LOG = logging.getLogger("vffnull.scenario")

_NAME_RE = re.compile(rf"[A-Za-z0-9][A-Za-z0-9._-]{{0,{limits.MAX_NAME_LENGTH - 1}}}")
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
        ScenarioError: A missing, unknown or invalid key, a value out of the bounds of
            :mod:`.limits`; the message names ``source`` and the key path.
        ExpressionError: An expression string that is not an allowed function of ``t``, or
            one that fails during the run (:class:`~vffnull.expressions.EvaluationError`).
    """
    c = Checker(source)
    if isinstance(data, Mapping) and "scenario" in data and "robot" not in data:
        raise c.fail(
            "scenario",
            "this is a sweep file (a 'scenario' to sweep, no [robot]): run it with "
            "`vffnull sweep`, or give the scenario file itself",
        )
    if not isinstance(base_dir, str | os.PathLike):
        raise ScenarioError(
            f"scenario_from_dict: base_dir must be a folder (str or Path), got "
            f"{type(base_dir).__name__}"
        )
    base_dir = Path(base_dir)
    limits.check_nesting(data, source)
    d = c.table(data, "", ROOT)
    name = d["name"]
    if not isinstance(name, str) or not _NAME_RE.fullmatch(name):
        raise c.fail(
            "name",
            f"expected a safe directory name (1 to {limits.MAX_NAME_LENGTH} letters, digits, "
            f"'.', '_' or '-', starting with a letter or a digit), {found(name)}",
        )
    description = d.get("description", "")
    if not isinstance(description, str):
        raise c.fail("description", f"expected a string, {found(description)}")
    duration = c.number(d["duration"], "duration", minimum=0.0, strict=True)
    robot, raw_robot = sections.robot(c, d["robot"], base_dir)
    reference, raw_reference = sections.reference(c, d["reference"], robot)
    controller, raw_controller = sections.controller(c, d["controller"], robot.m)
    limits.check_ticks(c, duration, controller.rate_hz)
    field, raw_field = sections.field(c, d["field"])
    obstacles, raw_obstacles = obstacle_table.obstacles(c, d.get("obstacles", []))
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
        external_force, raw["external_force"] = sections.external_force(c, d["external_force"])
    sim, raw["sim"] = sections.sim(c, d.get("sim", {}), controller.rate_hz)
    metrics, raw["metrics"] = sections.metrics(c, d.get("metrics", {}))
    joint_limits, raw["joint_limits"] = sections.joint_limits(c, d.get("joint_limits", {}))
    scenario = Scenario(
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
        joint_limits=joint_limits,
    )
    limits.check_expressions(scenario.trajectories(), duration, controller.rate_hz)
    return scenario


def load_scenario(path: str | Path, overrides: Sequence[str] = ()) -> Scenario:
    """Read, override and validate a scenario file.

    Args:
        path: The TOML scenario file, or the name of a shipped scenario (``"paper_case1"``,
            see :mod:`vffnull.resources`) when no file of that name exists.
        overrides: ``KEY=VALUE`` overrides, see :func:`~.overrides.apply_overrides`.

    Returns:
        The validated scenario; relative paths in it are resolved against the file's folder.

    Raises:
        ScenarioError: A file that cannot be read, a TOML syntax error (the message gives the
            line), or any error of :func:`~.overrides.apply_overrides` and
            :func:`scenario_from_dict`.
    """
    if not isinstance(path, str | os.PathLike):
        raise ScenarioError(f"load_scenario: path must be a file or a scenario name, got {path!r}")
    if isinstance(overrides, str | bytes) or not isinstance(overrides, Sequence):
        raise ScenarioError(
            f"load_scenario: overrides must be a list of 'KEY=VALUE' strings, got {overrides!r}"
            + (f" (write [{overrides!r}])" if isinstance(overrides, str) else "")
        )
    if not os.fspath(path).strip():
        raise ScenarioError(
            "load_scenario: the scenario's name is empty; give a TOML file or a shipped "
            "scenario's name (vffnull scenarios lists them)"
        )
    file, note = find_scenario_file(path)
    if note is not None:
        _LOG.warning("%s", note)
    source = str(file)
    try:
        if file.exists() and not file.is_file():  # a folder, a device, a FIFO: never read
            raise ScenarioError(f"{printable(source)}: the scenario is not a regular file")
        with file.open("rb") as fh:
            content = fh.read(limits.MAX_FILE_BYTES + 1)
    except FileNotFoundError:
        hint = "" if file.parent.name else f"; {unknown_scenario_hint(source)}"
        raise ScenarioError(f"{printable(source)}: scenario file not found{hint}") from None
    except OSError as exc:
        raise ScenarioError(
            f"{printable(source)}: cannot read the scenario file: {printable(str(exc))}"
        ) from exc
    if len(content) > limits.MAX_FILE_BYTES:
        raise ScenarioError(
            f"{printable(source)}: the scenario file is larger than the limit of "
            f"{limits.MAX_FILE_BYTES:,} bytes"
        )
    try:
        # ("utf-8-sig": a byte-order mark, as some Windows editors write, is read as nothing)
        text = content.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise ScenarioError(f"{printable(source)}: cannot read the scenario file: {exc}") from exc
    data = _parse_toml(text, source)
    limits.check_nesting(data, source)
    data = apply_overrides(data, overrides, source=source)
    try:
        return scenario_from_dict(data, base_dir=file.resolve().parent, source=source)
    except ScenarioError as exc:
        # (an expression's own error keeps its kind and attributes: it names the key path and
        # the expression already)
        plain = type(exc) is ScenarioError
        blamed = blame_override(str(exc), overrides, source) if overrides and plain else None
        if blamed is None:
            raise
        raise ScenarioError(blamed) from None


def _parse_toml(text: str, source: str) -> dict[str, Any]:
    """The parsed TOML text; any failure is one :class:`ScenarioError` line."""
    where = printable(source)
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        match = _LINE_RE.search(str(exc))
        at = f"line {match.group(1)}, column {match.group(2)}" if match else "unknown line"
        message = _LINE_RE.sub("", str(exc)).strip()
        if message.startswith("Cannot overwrite a value"):  # (tomllib's words for it)
            message += " (a key given twice in its table?)"
        raise ScenarioError(f"{where}: TOML syntax error at {at}: {message}") from exc
    except RecursionError:
        raise ScenarioError(
            f"{where}: arrays or inline tables nested too deep to read (at most "
            f"{limits.MAX_NESTING} levels are allowed; a scenario needs 3)"
        ) from None
    except ValueError:  # Python refuses integers of more than 4300 digits
        raise ScenarioError(
            f"{where}: an integer too long to read (thousands of digits); expected numbers that "
            "fit a float"
        ) from None
