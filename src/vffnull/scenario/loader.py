"""Scenario files: parse and validate the TOML description of one simulation run.

A scenario file names the robot, the task-space reference, the controller gains, the virtual
force field, the obstacles, an optional external force and the simulation settings. This module
turns it into frozen dataclasses, refusing unknown keys and invalid values with a message that
names the file, the key path (``obstacles[1].radius``, ``controller.Kp``), what was found and
what is valid.

No robot is loaded here: the checks that need the kinematic chain (the length of ``q0`` and
``Kv``, the redundancy that fixes the length of ``K_theta``, joint limits, locked joint names)
are left to the assembler, which gets everything it needs from :class:`RobotSpec` and
:class:`ControllerSpec` (see :func:`resolve_gain`).

Units are SI throughout: metres, seconds, radians, newtons, hertz.

Example::

    name = "panda_circle"
    duration = 10.0

    [robot]
    example_robot = "panda"
    tip = "panda_hand"
    task = "xyz"
    q0 = [0.0, -0.5, 0.0, -2.0, 0.0, 1.5, 0.8]

    [reference]
    position = ["0.4 + 0.1*cos(t)", "0.1*sin(t)", 0.5]

    [controller]
    Ks = 20.0
    Kp = [100.0, 100.0, 100.0]
    K_theta = 5.0
    Kv = 2.0

    [field]
    gamma = 1.0
    eta0 = 0.3
    eta_min = 0.02

    [[obstacles]]
    name = "ball"
    shape = "sphere"
    radius = 0.05
    position = [0.5, 0.0, "0.4 + 0.05*sin(t)"]

Overrides (``KEY=VALUE`` with a dotted key path, see :func:`apply_overrides`) are applied to
the parsed dictionary before validation, so they are validated like the file itself.
"""

from __future__ import annotations

import copy
import dataclasses
import math
import re
import tomllib
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any, Literal, cast

from .errors import ScenarioError
from .trajectory import Trajectory

__all__ = [
    "ControllerSpec",
    "ExternalForceSpec",
    "FieldSpec",
    "MetricsSpec",
    "ObstacleSpec",
    "RobotSpec",
    "Scenario",
    "SimSpec",
    "apply_overrides",
    "load_scenario",
    "resolve_gain",
    "scenario_from_dict",
]

#: The obstacle shapes, each with the size keys it takes (all required).
SHAPE_SIZES: Mapping[str, tuple[str, ...]] = {
    "sphere": ("radius",),
    "cylinder": ("radius", "length"),
    "box": ("size",),
    "capsule": ("radius", "length"),
}
_SIZE_KEYS = ("radius", "length", "size")
_TASK_LETTERS = "xyz"
_SINGULARITY_MODES = ("damp", "raise")
_LAWS = ("paper", "inverse_dynamics")
_NAME_RE = re.compile(r"[A-Za-z0-9][A-Za-z0-9._-]{0,99}")
_DT_TOLERANCE = 1e-9

Gain = float | tuple[float, ...]


# ---------------------------------------------------------------------------------------------
# Dataclasses
# ---------------------------------------------------------------------------------------------


@dataclasses.dataclass(frozen=True)
class RobotSpec:
    """The robot of a scenario, not yet loaded.

    Attributes:
        urdf: The URDF file, resolved against the scenario file's folder (it exists), or None
            when ``example_robot`` is given.
        example_robot: The name of a robot of the ``example-robot-data`` package, or None when
            ``urdf`` is given. Exactly one of ``urdf`` and ``example_robot`` is set.
        tip: The name of the frame whose position is controlled.
        task: The controlled components of the tip position, distinct letters from ``"xyz"`` in
            the order of the reference components (for instance ``"xy"``); ``m = len(task)``.
        q0: The initial configuration [rad or m], one entry per actuated (unlocked) joint; its
            length is checked against the chain by the assembler.
        q_rest: The rest configuration of the null-space impedance [rad or m], or None for
            ``q0`` (see :attr:`rest`); same length as ``q0``.
        locked: Joints removed from the chain, mapped to the value [rad or m] they are locked
            at; the names are checked by the assembler.
        gravity: The gravity vector in the world frame [m/s^2].
        singularity: What to do when the task Jacobian loses rank: ``"damp"`` (damped least
            squares) or ``"raise"`` (a :class:`~vffnull.errors.SingularityError`).
    """

    urdf: Path | None
    example_robot: str | None
    tip: str
    task: str
    q0: tuple[float, ...]
    q_rest: tuple[float, ...] | None
    locked: dict[str, float] = dataclasses.field(hash=False)
    gravity: tuple[float, float, float]
    singularity: Literal["damp", "raise"]

    @property
    def rest(self) -> tuple[float, ...]:
        """The rest configuration of the null-space impedance [rad or m]: ``q_rest`` or ``q0``."""
        return self.q0 if self.q_rest is None else self.q_rest

    @property
    def m(self) -> int:
        """The task dimension ``len(task)``."""
        return len(self.task)


@dataclasses.dataclass(frozen=True)
class ControllerSpec:
    """The gains and the control law.

    Attributes:
        rate_hz: The control rate [Hz]; the control period is ``1 / rate_hz`` [s].
        Ks: The task-space sliding gain, one positive entry per task component [1/s].
        Kp: The task-space feedback gain, one positive entry per task component.
        K_theta: The null-space impedance gain, a positive scalar (for every null-space
            coordinate) or one entry per null-space coordinate; the redundancy ``r`` is only
            known once the robot is loaded, see :meth:`K_theta_for`.
        Kv: The joint damping gain, a non-negative scalar or one entry per joint, see
            :meth:`Kv_for`.
        law: ``"paper"`` (the control law as published) or ``"inverse_dynamics"``.
    """

    rate_hz: float
    Ks: tuple[float, ...]
    Kp: tuple[float, ...]
    K_theta: Gain
    Kv: Gain
    law: Literal["paper", "inverse_dynamics"]

    @property
    def period(self) -> float:
        """The control period ``1 / rate_hz`` [s]."""
        return 1.0 / self.rate_hz

    def K_theta_for(self, r: int, source: str = "<scenario>") -> tuple[float, ...]:
        """``K_theta`` as ``r`` entries (the redundancy of the loaded robot).

        Raises:
            ScenarioError: A list ``K_theta`` whose length is not ``r``.
        """
        return resolve_gain(self.K_theta, r, "controller.K_theta", source, "redundancy r")

    def Kv_for(self, n: int, source: str = "<scenario>") -> tuple[float, ...]:
        """``Kv`` as ``n`` entries (the number of joints of the loaded robot).

        Raises:
            ScenarioError: A list ``Kv`` whose length is not ``n``.
        """
        return resolve_gain(self.Kv, n, "controller.Kv", source, "number of joints n")


@dataclasses.dataclass(frozen=True)
class FieldSpec:
    """The virtual repulsive force field.

    Attributes:
        enabled: Whether the field acts at all.
        gamma: The field gain (>= 0).
        eta0: The distance of influence [m]: no force beyond it (> 0).
        eta_min: The smallest distance the field formula is evaluated at [m]
            (``0 < eta_min < eta0``).
        f_max: The force saturation [N], or None for the value of the field at ``eta_min``
            (continuous saturation).
        exact_gradient: True for the exact gradient of the potential; False for the formula
            as printed in the paper (eq. 28), which drops a ``1/eta^2`` factor.
    """

    enabled: bool
    gamma: float
    eta0: float
    eta_min: float
    f_max: float | None
    exact_gradient: bool


@dataclasses.dataclass(frozen=True)
class ObstacleSpec:
    """One obstacle.

    Cylinders and capsules have their axis along the world z axis; every shape is centred at
    ``position``.

    Attributes:
        name: A name unique among the scenario's obstacles.
        shape: ``"sphere"``, ``"cylinder"``, ``"box"`` or ``"capsule"``.
        radius: The radius [m] of a sphere, cylinder or capsule; None for a box.
        length: The length along z [m] of a cylinder, or of the cylindrical part of a capsule
            (the distance between the centres of its end spheres); None otherwise.
        size: The edge lengths (x, y, z) [m] of a box; None otherwise.
        position: The centre [m] as a 3-dimensional trajectory of time.
        color: An RGB colour with entries in [0, 1] for the viewer, or None for the default.
    """

    name: str
    shape: Literal["sphere", "cylinder", "box", "capsule"]
    radius: float | None
    length: float | None
    size: tuple[float, float, float] | None
    position: Trajectory
    color: tuple[float, float, float] | None


@dataclasses.dataclass(frozen=True)
class ExternalForceSpec:
    """A force applied at the tip.

    Attributes:
        force: The force [N] in the world frame as a 3-dimensional trajectory of time.
        measured: Whether the controller is given the force (True) or it is an unmodelled
            disturbance (False).
    """

    force: Trajectory
    measured: bool


@dataclasses.dataclass(frozen=True)
class SimSpec:
    """The integration settings.

    Attributes:
        dt: The integration step [s]; the control period is ``substeps * dt``.
        log_every: Log one sample every ``log_every`` integration steps (>= 1).
        substeps: The number of integration steps per control period (>= 1).
    """

    dt: float
    log_every: int
    substeps: int


@dataclasses.dataclass(frozen=True)
class MetricsSpec:
    """The settings of the run metrics.

    Attributes:
        settle_time: The initial transient [s] left out of the steady-state metrics (>= 0).
    """

    settle_time: float


@dataclasses.dataclass(frozen=True)
class Scenario:
    """A validated scenario.

    Attributes:
        name: A safe directory name (letters, digits, ``.``, ``_``, ``-``; starts with a letter
            or digit), used for the output folder.
        description: Free text.
        duration: The simulated time [s] (> 0).
        robot: The robot, see :class:`RobotSpec`.
        reference: The task-space reference position [m], a trajectory of dimension
            ``len(robot.task)``.
        controller: The gains and law, see :class:`ControllerSpec`.
        field: The virtual force field, see :class:`FieldSpec`.
        obstacles: The obstacles, possibly none.
        external_force: A force at the tip, or None.
        sim: The integration settings, see :class:`SimSpec`.
        metrics: The metrics settings, see :class:`MetricsSpec`.
        raw: The validated dictionary after overrides, with the defaults filled in (keys whose
            value is None are left out); JSON-serialisable, to be written into the outputs.
            ``scenario_from_dict(raw, base_dir=base_dir)`` gives back an equivalent scenario.
        source: Where the scenario came from (the file path, or ``"<dict>"``).
        base_dir: The folder relative paths (``robot.urdf``) are resolved against.
    """

    name: str
    description: str
    duration: float
    robot: RobotSpec
    reference: Trajectory
    controller: ControllerSpec
    field: FieldSpec
    obstacles: tuple[ObstacleSpec, ...]
    external_force: ExternalForceSpec | None
    sim: SimSpec
    metrics: MetricsSpec
    raw: dict[str, Any] = dataclasses.field(hash=False, repr=False)
    source: str
    base_dir: Path

    def with_duration(self, duration: float) -> Scenario:
        """A copy with another duration [s] (the ``--duration`` option).

        Raises:
            ScenarioError: A duration that is not a finite number > 0.
        """
        d = _Checker(self.source).number(duration, "duration", minimum=0.0, strict=True)
        raw = copy.deepcopy(self.raw)
        raw["duration"] = d
        # validated again: the trajectories are checked at t = duration
        return scenario_from_dict(raw, base_dir=self.base_dir, source=self.source)


# ---------------------------------------------------------------------------------------------
# The schema (the valid keys, for unknown-key errors and override paths)
# ---------------------------------------------------------------------------------------------


@dataclasses.dataclass(frozen=True)
class _Value:
    """A leaf; ``indexable`` when it may be a list (an override may set one entry)."""

    indexable: bool = False


@dataclasses.dataclass(frozen=True)
class _Map:
    """A table with free keys (joint names), each mapped to a value."""


@dataclasses.dataclass(frozen=True)
class _Table:
    """A table with a fixed set of keys."""

    keys: Mapping[str, _Node]
    required: frozenset[str] = frozenset()


@dataclasses.dataclass(frozen=True)
class _Tables:
    """An array of tables (``[[obstacles]]``)."""

    item: _Table


_Node = _Value | _Map | _Table | _Tables

_V = _Value()
_L = _Value(indexable=True)

_ROBOT = _Table(
    {
        "urdf": _V,
        "example_robot": _V,
        "tip": _V,
        "task": _V,
        "q0": _L,
        "q_rest": _L,
        "locked": _Map(),
        "gravity": _L,
        "singularity": _V,
    },
    frozenset({"tip", "task", "q0"}),
)
_REFERENCE = _Table({"position": _L}, frozenset({"position"}))
_CONTROLLER = _Table(
    {"rate_hz": _V, "Ks": _L, "Kp": _L, "K_theta": _L, "Kv": _L, "law": _V},
    frozenset({"Ks", "Kp", "K_theta", "Kv"}),
)
_FIELD = _Table(
    {
        "enabled": _V,
        "gamma": _V,
        "eta0": _V,
        "eta_min": _V,
        "f_max": _V,
        "exact_gradient": _V,
    },
    frozenset({"gamma", "eta0", "eta_min"}),
)
_OBSTACLE = _Table(
    {
        "name": _V,
        "shape": _V,
        "radius": _V,
        "length": _V,
        "size": _L,
        "position": _L,
        "color": _L,
    },
    frozenset({"name", "shape", "position"}),
)
_EXTERNAL_FORCE = _Table({"force": _L, "measured": _V}, frozenset({"force"}))
_SIM = _Table({"dt": _V, "log_every": _V})
_METRICS = _Table({"settle_time": _V})
_ROOT = _Table(
    {
        "name": _V,
        "description": _V,
        "duration": _V,
        "robot": _ROBOT,
        "reference": _REFERENCE,
        "controller": _CONTROLLER,
        "field": _FIELD,
        "obstacles": _Tables(_OBSTACLE),
        "external_force": _EXTERNAL_FORCE,
        "sim": _SIM,
        "metrics": _METRICS,
    },
    frozenset({"name", "duration", "robot", "reference", "controller", "field"}),
)


def _where(path: str) -> str:
    """``in [robot]``-style wording of a table path, for messages."""
    if not path:
        return "at the top level"
    return f"in {path}" if path.endswith("]") else f"in [{path}]"


def _join(path: str, key: str) -> str:
    return f"{path}.{key}" if path else key


def _valid_keys(table: _Table) -> str:
    return ", ".join(sorted(table.keys, key=str.lower))


# ---------------------------------------------------------------------------------------------
# Value checks
# ---------------------------------------------------------------------------------------------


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


def _short(value: object) -> str:
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


def _found(value: object) -> str:
    return f"found {_short(value)} ({_type_name(value)})"


def _is_number(value: object) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


class _Checker:
    """Value checks whose errors name the source and the key path."""

    def __init__(self, source: str) -> None:
        self.source = source

    def fail(self, path: str, message: str) -> ScenarioError:
        """A :class:`ScenarioError` ``"<source>: <path>: <message>"`` (to raise)."""
        return ScenarioError(
            f"{self.source}: {path}: {message}" if path else f"{self.source}: {message}"
        )

    def table(self, value: object, path: str, schema: _Table) -> dict[str, Any]:
        """A table with no unknown keys and every required key."""
        if not isinstance(value, Mapping):
            raise self.fail(path, f"expected a table, {_found(value)}")
        unknown = [k for k in value if k not in schema.keys]
        if unknown:
            key = unknown[0]
            raise ScenarioError(
                f"{self.source}: {_join(path, str(key))}: unknown key {str(key)!r} "
                f"{_where(path)}; valid keys: {_valid_keys(schema)}"
            )
        for key in sorted(schema.keys, key=str.lower):
            if key in schema.required and key not in value:
                raise self.fail(
                    _join(path, key),
                    f"missing required key {key!r} {_where(path)}",
                )
        return dict(value)

    def string(self, value: object, path: str, *, choices: Sequence[str] = ()) -> str:
        """A non-empty string, one of ``choices`` if given."""
        if choices:
            valid = "one of " + ", ".join(repr(c) for c in choices)
            if not isinstance(value, str) or value not in choices:
                raise self.fail(path, f"expected {valid}, {_found(value)}")
            return value
        if not isinstance(value, str) or not value.strip():
            raise self.fail(path, f"expected a non-empty string, {_found(value)}")
        return value

    def boolean(self, value: object, path: str) -> bool:
        """``true`` or ``false``."""
        if not isinstance(value, bool):
            raise self.fail(path, f"expected true or false, {_found(value)}")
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
    ) -> float:
        """A finite number (an integer or a float, not a boolean) within bounds.

        Args:
            value: The value to check.
            path: The key path, for messages.
            minimum: The lower bound, or None.
            strict: Whether the lower bound is excluded.
            maximum: An exclusive upper bound, or None.
            maximum_text: How to name the upper bound in messages (default: its value).
        """
        bound = ""
        if minimum is not None:
            bound = f" {'>' if strict else '>='} {minimum:g}"
        if maximum is not None:
            bound += f"{' and' if bound else ''} < {maximum_text or format(maximum, 'g')}"
        expected = f"expected a finite number{bound}"
        if not _is_number(value):
            raise self.fail(path, f"{expected}, {_found(value)}")
        x = float(cast(float, value))
        if not math.isfinite(x):
            raise self.fail(path, f"{expected}, {_found(value)}")
        if minimum is not None and (x < minimum or (strict and x == minimum)):
            raise self.fail(path, f"{expected}, {_found(value)}")
        if maximum is not None and x >= maximum:
            raise self.fail(path, f"{expected}, {_found(value)}")
        return x

    def integer(self, value: object, path: str, *, minimum: int) -> int:
        """An integer >= ``minimum``."""
        if not isinstance(value, int) or isinstance(value, bool) or value < minimum:
            raise self.fail(path, f"expected an integer >= {minimum}, {_found(value)}")
        return value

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
            raise self.fail(path, f"expected an array of numbers, {_found(value)}")
        if not value:
            raise self.fail(path, "expected a non-empty array of numbers, found []")
        if length is not None and len(value) != length:
            why = f" ({length_text})" if length_text else ""
            raise self.fail(
                path, f"expected {length} entries{why}, found {len(value)}: {_short(value)}"
            )
        out = []
        for i, item in enumerate(value):
            sub = f"{path}[{i}]"
            if inclusive_maximum and maximum is not None:
                x = self.number(item, sub, minimum=minimum, strict=strict)
                if x > maximum:
                    raise self.fail(
                        sub, f"expected a number in [{minimum:g}, {maximum:g}], {_found(item)}"
                    )
            else:
                x = self.number(item, sub, minimum=minimum, strict=strict, maximum=maximum)
            out.append(x)
        return tuple(out)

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
                f"expected a number {sign} or an array of such numbers{count}, {_found(value)}",
            )
        return self.number(value, path, minimum=0.0, strict=strict)

    def trajectory(
        self,
        value: object,
        path: str,
        *,
        length: int,
        length_text: str,
        duration: float,
        jets: bool = False,
    ) -> Trajectory:
        """A trajectory of time: an array of numbers or expression strings of ``t``.

        The trajectory is evaluated at ``t = 0`` and ``t = duration``, so that a formula that
        is undefined there is refused now rather than during the run; with ``jets`` its first
        and second derivatives too (a reference).
        """
        if not isinstance(value, list | tuple):
            raise self.fail(
                path,
                f"expected an array of {length} numbers or expression strings of t "
                f"({length_text}), {_found(value)}",
            )
        if len(value) != length:
            raise self.fail(
                path,
                f"expected {length} entries ({length_text}), found {len(value)}: {_short(value)}",
            )
        try:
            trajectory = Trajectory.from_spec(list(value), path)
            for t in (0.0, duration):
                if jets:
                    trajectory.evaluate(t)
                else:
                    trajectory.position_at(t)
        except ScenarioError as exc:  # ExpressionError included: keep the class
            raise type(exc)(f"{self.source}: {exc}") from exc
        return trajectory


def resolve_gain(
    gain: Gain, n: int, field: str, source: str = "<scenario>", what: str = "entries"
) -> tuple[float, ...]:
    """A gain as ``n`` entries: a scalar repeated, or an array checked to have length ``n``.

    Used by the assembler once the robot is loaded (``controller.K_theta`` needs the
    redundancy ``r``, ``controller.Kv`` the number of joints ``n``).

    Args:
        gain: A scalar or a tuple, as in :class:`ControllerSpec`.
        n: The number of entries wanted.
        field: The key path, for messages (``"controller.Kv"``).
        source: The scenario file, for messages.
        what: What ``n`` is, for messages (``"number of joints n"``).

    Returns:
        The ``n`` entries.

    Raises:
        ScenarioError: An array of another length.
    """
    if isinstance(gain, tuple | list):
        if len(gain) != n:
            raise ScenarioError(
                f"{source}: {field}: expected a scalar or {n} entries ({what} = {n} for this "
                f"robot), found {len(gain)}: {list(gain)!r}"
            )
        return tuple(float(g) for g in gain)
    return (float(gain),) * n


# ---------------------------------------------------------------------------------------------
# Validation
# ---------------------------------------------------------------------------------------------


def _robot(c: _Checker, value: object, base_dir: Path) -> tuple[RobotSpec, dict[str, Any]]:
    d = c.table(value, "robot", _ROBOT)
    has_urdf, has_example = "urdf" in d, "example_robot" in d
    if has_urdf == has_example:
        found = "both" if has_urdf else "neither"
        raise c.fail(
            "robot.urdf",
            f"exactly one of 'robot.urdf' (a URDF file) and 'robot.example_robot' (a robot "
            f"name of example-robot-data) is required, found {found}",
        )
    raw: dict[str, Any] = {}
    urdf: Path | None = None
    example: str | None = None
    if has_urdf:
        text = c.string(d["urdf"], "robot.urdf")
        urdf = (base_dir / Path(text).expanduser()).resolve()
        if not urdf.is_file():
            raise c.fail(
                "robot.urdf",
                f"URDF file not found: {text!r} (resolved against the scenario's folder to "
                f"{str(urdf)!r})",
            )
        raw["urdf"] = text
    else:
        example = c.string(d["example_robot"], "robot.example_robot")
        raw["example_robot"] = example
    tip = c.string(d["tip"], "robot.tip")
    task = d["task"]
    if (
        not isinstance(task, str)
        or not task
        or any(ch not in _TASK_LETTERS for ch in task)
        or len(set(task)) != len(task)
    ):
        raise c.fail(
            "robot.task",
            f"expected distinct letters from 'xyz' (such as 'xy' or 'xyz'), {_found(task)}",
        )
    q0 = c.numbers(d["q0"], "robot.q0")
    q_rest = None
    if "q_rest" in d:
        q_rest = c.numbers(d["q_rest"], "robot.q_rest", length=len(q0), length_text="len(q0)")
    locked_in = d.get("locked", {})
    if not isinstance(locked_in, Mapping):
        raise c.fail("robot.locked", f"expected a table of joint name = value, {_found(locked_in)}")
    locked = {
        str(k): c.number(v, f"robot.locked.{k}")
        for k, v in cast(Mapping[str, Any], locked_in).items()
    }
    gravity = c.numbers(
        d.get("gravity", [0.0, 0.0, -9.81]), "robot.gravity", length=3, length_text="x, y, z"
    )
    singularity = c.string(
        d.get("singularity", "damp"), "robot.singularity", choices=_SINGULARITY_MODES
    )
    spec = RobotSpec(
        urdf=urdf,
        example_robot=example,
        tip=tip,
        task=task,
        q0=q0,
        q_rest=q_rest,
        locked=locked,
        gravity=(gravity[0], gravity[1], gravity[2]),
        singularity=cast(Literal["damp", "raise"], singularity),
    )
    raw.update(tip=tip, task=task, q0=list(q0))
    if q_rest is not None:
        raw["q_rest"] = list(q_rest)
    raw.update(locked=dict(locked), gravity=list(gravity), singularity=singularity)
    return spec, raw


def _controller(c: _Checker, value: object, m: int) -> tuple[ControllerSpec, dict[str, Any]]:
    d = c.table(value, "controller", _CONTROLLER)
    rate = c.number(d.get("rate_hz", 1000.0), "controller.rate_hz", minimum=0.0, strict=True)
    what = "one per task component, len(robot.task)"
    ks = c.gain(d["Ks"], "controller.Ks", strict=True, length=m, what=what)
    kp = c.gain(d["Kp"], "controller.Kp", strict=True, length=m, what=what)
    k_theta = c.gain(d["K_theta"], "controller.K_theta", strict=True)
    kv = c.gain(d["Kv"], "controller.Kv", strict=False)
    law = c.string(d.get("law", "paper"), "controller.law", choices=_LAWS)
    spec = ControllerSpec(
        rate_hz=rate,
        Ks=resolve_gain(ks, m, "controller.Ks", c.source),
        Kp=resolve_gain(kp, m, "controller.Kp", c.source),
        K_theta=k_theta,
        Kv=kv,
        law=cast(Literal["paper", "inverse_dynamics"], law),
    )

    def plain(g: Gain) -> float | list[float]:
        return list(g) if isinstance(g, tuple) else g

    raw = {
        "rate_hz": rate,
        "Ks": plain(ks),
        "Kp": plain(kp),
        "K_theta": plain(k_theta),
        "Kv": plain(kv),
        "law": law,
    }
    return spec, raw


def _field(c: _Checker, value: object) -> tuple[FieldSpec, dict[str, Any]]:
    d = c.table(value, "field", _FIELD)
    enabled = c.boolean(d.get("enabled", True), "field.enabled")
    gamma = c.number(d["gamma"], "field.gamma", minimum=0.0)
    eta0 = c.number(d["eta0"], "field.eta0", minimum=0.0, strict=True)
    eta_min = c.number(
        d["eta_min"],
        "field.eta_min",
        minimum=0.0,
        strict=True,
        maximum=eta0,
        maximum_text=f"field.eta0 = {eta0:g}",
    )
    f_max = None
    if "f_max" in d:
        f_max = c.number(d["f_max"], "field.f_max", minimum=0.0, strict=True)
    exact = c.boolean(d.get("exact_gradient", True), "field.exact_gradient")
    spec = FieldSpec(enabled, gamma, eta0, eta_min, f_max, exact)
    raw: dict[str, Any] = {"enabled": enabled, "gamma": gamma, "eta0": eta0, "eta_min": eta_min}
    if f_max is not None:
        raw["f_max"] = f_max
    raw["exact_gradient"] = exact
    return spec, raw


def _obstacles(
    c: _Checker, value: object, duration: float
) -> tuple[tuple[ObstacleSpec, ...], list[dict[str, Any]]]:
    if not isinstance(value, list | tuple):
        raise c.fail("obstacles", f"expected an array of tables ([[obstacles]]), {_found(value)}")
    specs: list[ObstacleSpec] = []
    raws: list[dict[str, Any]] = []
    seen: dict[str, int] = {}
    for i, item in enumerate(value):
        path = f"obstacles[{i}]"
        d = c.table(item, path, _OBSTACLE)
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
        for key in _SIZE_KEYS:
            if key in d and key not in sizes:
                raise c.fail(
                    f"{path}.{key}",
                    f"{key!r} is not a size of a {shape}; a {shape} takes "
                    + " and ".join(repr(s) for s in sizes),
                )
        for key in sizes:
            if key not in d:
                raise c.fail(
                    f"{path}.{key}",
                    f"missing required key {key!r}: a {shape} takes "
                    + " and ".join(repr(s) for s in sizes),
                )
        raw: dict[str, Any] = {"name": name, "shape": shape}
        radius = length = None
        size = None
        if "radius" in sizes:
            radius = c.number(d["radius"], f"{path}.radius", minimum=0.0, strict=True)
            raw["radius"] = radius
        if "length" in sizes:
            length = c.number(d["length"], f"{path}.length", minimum=0.0, strict=True)
            raw["length"] = length
        if "size" in sizes:
            s = c.numbers(
                d["size"],
                f"{path}.size",
                length=3,
                length_text="x, y, z",
                minimum=0.0,
                strict=True,
            )
            size = (s[0], s[1], s[2])
            raw["size"] = list(s)
        position = c.trajectory(
            d["position"], f"{path}.position", length=3, length_text="x, y, z", duration=duration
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
                radius=radius,
                length=length,
                size=size,
                position=position,
                color=color,
            )
        )
        raws.append(raw)
    return tuple(specs), raws


def _sim(c: _Checker, value: object, rate_hz: float) -> tuple[SimSpec, dict[str, Any]]:
    d = c.table(value, "sim", _SIM)
    period = 1.0 / rate_hz
    dt = c.number(d.get("dt", period), "sim.dt", minimum=0.0, strict=True)
    substeps = round(period / dt)
    if substeps < 1 or abs(substeps * dt - period) > _DT_TOLERANCE * period:
        raise c.fail(
            "sim.dt",
            f"found {dt!r}, which does not divide the control period 1/controller.rate_hz = "
            f"{period!r} s; expected the period divided by a whole number (such as {period!r}, "
            f"{period / 2!r} or {period / 10!r})",
        )
    log_every = c.integer(d.get("log_every", 10), "sim.log_every", minimum=1)
    return SimSpec(dt, log_every, substeps), {"dt": dt, "log_every": log_every}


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
    c = _Checker(source)
    base_dir = Path(base_dir)
    d = c.table(data, "", _ROOT)
    name = d["name"]
    if not isinstance(name, str) or not _NAME_RE.fullmatch(name):
        raise c.fail(
            "name",
            "expected a safe directory name (1 to 100 letters, digits, '.', '_' or '-', "
            f"starting with a letter or a digit), {_found(name)}",
        )
    description = d.get("description", "")
    if not isinstance(description, str):
        raise c.fail("description", f"expected a string, {_found(description)}")
    duration = c.number(d["duration"], "duration", minimum=0.0, strict=True)
    robot, raw_robot = _robot(c, d["robot"], base_dir)
    m = robot.m

    ref = c.table(d["reference"], "reference", _REFERENCE)
    reference = c.trajectory(
        ref["position"],
        "reference.position",
        length=m,
        length_text=f"one per task component of robot.task = {robot.task!r}",
        duration=duration,
    )
    controller, raw_controller = _controller(c, d["controller"], m)
    field, raw_field = _field(c, d["field"])
    obstacles, raw_obstacles = _obstacles(c, d.get("obstacles", []), duration)

    external_force = None
    raw_force: dict[str, Any] | None = None
    if "external_force" in d:
        e = c.table(d["external_force"], "external_force", _EXTERNAL_FORCE)
        force = c.trajectory(
            e["force"],
            "external_force.force",
            length=3,
            length_text="x, y, z",
            duration=duration,
        )
        measured = c.boolean(e.get("measured", False), "external_force.measured")
        external_force = ExternalForceSpec(force, measured)
        raw_force = {"force": list(e["force"]), "measured": measured}

    sim, raw_sim = _sim(c, d.get("sim", {}), controller.rate_hz)
    mt = c.table(d.get("metrics", {}), "metrics", _METRICS)
    settle = c.number(mt.get("settle_time", 2.0), "metrics.settle_time", minimum=0.0)

    raw: dict[str, Any] = {
        "name": name,
        "description": description,
        "duration": duration,
        "robot": raw_robot,
        "reference": {"position": list(ref["position"])},
        "controller": raw_controller,
        "field": raw_field,
        "obstacles": raw_obstacles,
    }
    if raw_force is not None:
        raw["external_force"] = raw_force
    raw["sim"] = raw_sim
    raw["metrics"] = {"settle_time": settle}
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
        metrics=MetricsSpec(settle),
        raw=copy.deepcopy(raw),
        source=source,
        base_dir=base_dir,
    )


# ---------------------------------------------------------------------------------------------
# Overrides
# ---------------------------------------------------------------------------------------------


_Fail = Callable[[str], ScenarioError]


def _parse_value(text: str) -> Any:
    """A TOML value (``v = <text>``), or the text itself if that is not one TOML value."""
    try:
        parsed = tomllib.loads(f"v = {text}")
    except tomllib.TOMLDecodeError:
        return text
    if list(parsed) != ["v"]:
        return text
    return parsed["v"]


def _index(part: str, container: object, path: str, fail: _Fail) -> int:
    if not isinstance(container, list):
        raise fail(f"'{path}' is not an array here ({_found(container)}); cannot index it")
    if not re.fullmatch(r"\d+", part):
        raise fail(f"'{path}' is an array: expected an integer index after it, found {part!r}")
    i = int(part)
    if i >= len(container):
        valid = f"0 to {len(container) - 1}" if container else "none, the array is empty"
        raise fail(
            f"index {i} out of range for '{path}' ({len(container)} entries; valid: {valid})"
        )
    return i


def _set(data: dict[str, Any], parts: list[str], value: Any, fail: _Fail) -> None:
    """Set ``value`` at the key path ``parts`` of ``data``, checked against the schema."""
    node: _Node = _ROOT
    container: Any = data
    path = ""
    for depth, part in enumerate(parts):
        last = depth == len(parts) - 1
        if isinstance(node, _Table):
            if part not in node.keys:
                where = f"in [{path}]" if path else "at the top level"
                raise fail(
                    f"unknown key '{_join(path, part)}'; valid keys {where}: {_valid_keys(node)}"
                )
            child = node.keys[part]
            if not isinstance(container, dict):
                raise fail(f"'{path}' is not a table here ({_found(container)})")
            if last:
                container[part] = value
                return
            if part not in container:
                if isinstance(child, _Table | _Map):
                    container[part] = {}
                elif isinstance(child, _Tables):
                    raise fail(
                        f"'{_join(path, part)}' has no entries; index {parts[depth + 1]} is "
                        "out of range"
                    )
                else:
                    raise fail(
                        f"'{_join(path, part)}' is not set in the scenario; set it whole "
                        f"('{_join(path, part)}=[...]') before setting one entry"
                    )
            node, container, path = child, container[part], _join(path, part)
        elif isinstance(node, _Tables):
            i = _index(part, container, path, fail)
            if last:
                container[i] = value
                return
            node, container, path = node.item, container[i], f"{path}.{i}"
        elif isinstance(node, _Map):
            if not isinstance(container, dict):
                raise fail(f"'{path}' is not a table here ({_found(container)})")
            if not last:
                raise fail(f"'{_join(path, part)}' is a value; it has no keys under it")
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
            in the scenario schema (the message lists the valid keys at that level) or an index
            out of range. The values themselves are validated later by
            :func:`scenario_from_dict`.
    """
    out: dict[str, Any] = copy.deepcopy(dict(data))
    for override in overrides:

        def fail(message: str, override: str = override) -> ScenarioError:
            return ScenarioError(f"{source}: override {override!r}: {message}")

        if not isinstance(override, str) or "=" not in override:
            raise fail("expected KEY=VALUE (such as 'field.gamma=0'), found no '='")
        key, _, text = override.partition("=")
        parts = [p.strip() for p in key.strip().split(".")]
        if not key.strip() or any(not p for p in parts):
            raise fail(f"expected a dotted key path before '=', found {key.strip()!r}")
        _set(out, parts, _parse_value(text.strip()), fail)
    return out


# ---------------------------------------------------------------------------------------------
# Files
# ---------------------------------------------------------------------------------------------

_LINE_RE = re.compile(r"\(at line (\d+), column (\d+)\)")


def load_scenario(path: str | Path, overrides: Sequence[str] = ()) -> Scenario:
    """Read, override and validate a scenario file.

    Args:
        path: The TOML scenario file.
        overrides: ``KEY=VALUE`` overrides, see :func:`apply_overrides`.

    Returns:
        The validated scenario; relative paths in it are resolved against the file's folder.

    Raises:
        ScenarioError: A file that cannot be read, a TOML syntax error (the message gives the
            line), or any error of :func:`apply_overrides` and :func:`scenario_from_dict`.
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
