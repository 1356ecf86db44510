"""Validation of each table of a scenario file into its dataclass (``[[obstacles]]``: see
:mod:`.obstacle_table`).

Every function takes a :class:`~.checks.Checker` and the table as parsed, and returns the spec with
the table in its validated form (defaults filled in, keys whose value is None left out), which goes
into :attr:`~vffnull.scenario.Scenario.raw`. The tables are validated in the order of
:func:`~vffnull.scenario.scenario_from_dict`, each with what it needs of the earlier ones (the task
dimension ``m``, the control rate); the expressions of time are only compiled here and checked
over the whole run by :func:`~.limits.check_expressions`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any, Literal, cast

from vffnull.control.gains import GAIN_MAX, Rate
from vffnull.control.laws import LAWS
from vffnull.field.params import MESH_MODES
from vffnull.model.meshes import GEOMETRY_SOURCES
from vffnull.obstacles.trajectory import Trajectory
from vffnull.resources import find_shipped_robot, shipped_robot_names
from vffnull.scenario.checks import Checker, found
from vffnull.scenario.gains import Gain, PlainGain, inertial_gain, plain_gain, resolve_gain
from vffnull.scenario.limits import (
    GRAVITY_MAX,
    MAX_RATE_HZ,
    MAX_SUBSTEPS,
    MAX_TICKS,
    MIN_DT,
    MIN_RATE_HZ,
)
from vffnull.scenario.schema import (
    CONTROLLER,
    EXTERNAL_FORCE,
    FIELD,
    JOINT_LIMITS,
    METRICS,
    REFERENCE,
    ROBOT,
    SIM,
    XYZ,
)
from vffnull.scenario.specs import (
    ControllerSpec,
    ExternalForceSpec,
    FieldSpec,
    JointLimitsSpec,
    MetricsSpec,
    RobotSpec,
    SimSpec,
)
from vffnull.sim.plants import PLANTS

__all__ = [
    "Raw",
    "controller",
    "external_force",
    "field",
    "joint_limits",
    "metrics",
    "reference",
    "robot",
    "sim",
]

_TASK_LETTERS = "xyz"
_SINGULARITY_MODES = ("damp", "raise")
#: the largest field.f_max [N]
F_MAX_BOUND = 1e9
_TORQUE_LIMITS = ("none", "urdf")
_JOINT_DYNAMICS = ("none", "urdf")
_DT_TOLERANCE = 1e-9

#: A table in its validated form.
Raw = dict[str, Any]


def robot(c: Checker, value: object, base_dir: Path) -> tuple[RobotSpec, Raw]:
    """``[robot]``; a ``urdf`` path is resolved against ``base_dir`` and must exist (a bare
    file name that is not there may be a shipped robot's, ``planar_4dof.urdf``)."""
    d = c.table(value, "robot", ROBOT)
    has_urdf, has_example = "urdf" in d, "example_robot" in d
    if has_urdf == has_example:
        which = "both" if has_urdf else "neither"
        raise c.fail(
            "robot.urdf",
            f"exactly one of 'robot.urdf' (a URDF file) and 'robot.example_robot' (a robot "
            f"name of example-robot-data) is required, found {which}",
        )
    raw: Raw = {}
    urdf: Path | None = None
    example: str | None = None
    if has_urdf:
        text = c.string(d["urdf"], "robot.urdf")
        urdf = (base_dir / Path(text).expanduser()).resolve()
        if not urdf.exists():  # a bare file name: then a shipped robot's (a copied scenario's)
            urdf = find_shipped_robot(text) or urdf
        if urdf.is_dir():
            raise c.fail(
                "robot.urdf",
                f"{text!r} is a folder, not a URDF file (resolved to {str(urdf)!r}); name the "
                ".urdf file in it",
            )
        if not urdf.is_file():
            shipped = ", ".join(f"{name}.urdf" for name in shipped_robot_names())
            raise c.fail(
                "robot.urdf",
                f"URDF file not found: {text!r} (resolved against the scenario's folder to "
                f"{str(urdf)!r}; a bare file name may also be a shipped robot's: {shipped})",
            )
        raw["urdf"] = text
    else:
        example = c.string(d["example_robot"], "robot.example_robot")
        if "/" in example or "\\" in example or example.lower().endswith((".urdf", ".xml")):
            raise c.fail(
                "robot.example_robot",
                f"{example!r} is a path; example_robot takes a robot name of "
                "example-robot-data (such as 'panda'; `vffnull inspect --list` lists them): for "
                "a URDF file write robot.urdf, resolved against the scenario's folder",
            )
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
            f"expected distinct letters from 'xyz' (such as 'xy' or 'xyz'), {found(task)}",
        )
    q0 = c.numbers(d["q0"], "robot.q0")
    q_rest = None
    if "q_rest" in d:
        q_rest = c.numbers(d["q_rest"], "robot.q_rest", length=len(q0), length_text="len(q0)")
    locked_in = d.get("locked", {})
    if not isinstance(locked_in, Mapping):
        raise c.fail("robot.locked", f"expected a table of joint name = value, {found(locked_in)}")
    locked = {
        str(k): c.number(v, f"robot.locked.{k}")
        for k, v in cast(Mapping[str, Any], locked_in).items()
    }
    gravity = c.numbers(
        d.get("gravity", [0.0, 0.0, -9.81]), "robot.gravity", length=3, length_text=XYZ
    )
    if not math.hypot(*gravity) <= GRAVITY_MAX:  # (1e308 made every torque infinite)
        raise c.fail(
            "robot.gravity",
            f"|gravity| = {math.hypot(*gravity):g} m/s^2 is beyond {GRAVITY_MAX:g} m/s^2; "
            f"expected the gravity vector in m/s^2, such as [0, 0, -9.81], got {list(gravity)}",
        )
    singularity = c.string(
        d.get("singularity", "damp"), "robot.singularity", choices=_SINGULARITY_MODES
    )
    package_dirs = c.folders(d.get("package_dirs", []), "robot.package_dirs", base_dir)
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
        package_dirs=tuple(folder for _, folder in package_dirs),
    )
    raw.update(tip=tip, task=task, q0=list(q0))
    if q_rest is not None:
        raw["q_rest"] = list(q_rest)
    raw.update(locked=dict(locked), gravity=list(gravity), singularity=singularity)
    raw["package_dirs"] = [text for text, _ in package_dirs]
    return spec, raw


def reference(c: Checker, value: object, spec: RobotSpec) -> tuple[Trajectory, Raw]:
    """``[reference]``: one position entry per task component of ``spec``."""
    d = c.table(value, "reference", REFERENCE)
    position = c.trajectory(
        d["position"],
        "reference.position",
        length=spec.m,
        length_text=f"one per task component of robot.task = {spec.task!r}",
    )
    return position, {"position": list(d["position"])}


def controller(c: Checker, value: object, m: int) -> tuple[ControllerSpec, Raw]:
    """``[controller]``; ``Ks`` and ``Kp`` have ``m`` entries (the task dimension)."""
    d = c.table(value, "controller", CONTROLLER)
    rate = c.number(
        d.get("rate_hz", 1000.0),
        "controller.rate_hz",
        minimum=MIN_RATE_HZ,
        maximum=MAX_RATE_HZ,
        inclusive_maximum=True,
    )
    what = "one per task component, len(robot.task)"

    def gain(key: str, strict: bool, length: int | None = None, table: str = "") -> Gain:
        value, path = d[key], f"controller.{key}"
        if table and isinstance(value, Mapping):
            return inertial_gain(cast(Mapping[str, Any], value), path, c.source, table)
        return c.gain(value, path, strict=strict, length=length, what=what if length else "")

    ks = c.gain(d["Ks"], "controller.Ks", strict=True, length=m, what=what)
    kp = gain("Kp", True, m, "rate")
    k_theta = gain("K_theta", True, table="rate")
    kv = gain("Kv", False, table="omega")
    law = c.string(d.get("law", "paper"), "controller.law", choices=tuple(LAWS))
    check = c.boolean(d.get("check_gains", True), "controller.check_gains")
    limit_in = d.get("torque_limit", "none")
    limit: str | tuple[float, ...]
    if isinstance(limit_in, list | tuple):
        limit = c.numbers(limit_in, "controller.torque_limit", minimum=0.0, strict=True)
    elif isinstance(limit_in, str) and limit_in in _TORQUE_LIMITS:
        limit = limit_in
    else:
        valid = ", ".join(repr(x) for x in _TORQUE_LIMITS)
        raise c.fail(
            "controller.torque_limit",
            f"expected one of {valid} or an array of one limit [N m] > 0 per joint, "
            f"{found(limit_in)}",
        )
    kp_spec = (
        kp
        if isinstance(kp, Rate)
        else resolve_gain(cast(PlainGain, kp), m, "controller.Kp", c.source)
    )
    spec = ControllerSpec(
        rate_hz=rate,
        Ks=resolve_gain(cast(PlainGain, ks), m, "controller.Ks", c.source),
        Kp=kp_spec,
        K_theta=k_theta,
        Kv=kv,
        law=cast(Literal["paper", "inverse_dynamics"], law),
        check_gains=check,
        torque_limit=limit,
    )
    raw = {
        "rate_hz": rate,
        "Ks": plain_gain(ks),
        "Kp": plain_gain(kp),
        "K_theta": plain_gain(k_theta),
        "Kv": plain_gain(kv),
        "law": law,
        "check_gains": check,
        "torque_limit": list(limit) if isinstance(limit, tuple) else limit,
    }
    return spec, raw


def field(c: Checker, value: object) -> tuple[FieldSpec, Raw]:
    """``[field]``; ``eta_min`` is below ``eta0``."""
    d = c.table(value, "field", FIELD)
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
        f_max = c.number(
            d["f_max"],
            "field.f_max",
            minimum=0.0,
            strict=True,
            maximum=F_MAX_BOUND,
            inclusive_maximum=True,
            maximum_text=f"{F_MAX_BOUND:g} [N] (a force no arm withstands)",
        )
    exact = c.boolean(d.get("exact_gradient", True), "field.exact_gradient")
    meshes = c.string(d.get("meshes", "exact"), "field.meshes", choices=MESH_MODES)
    geometry = c.string(d.get("geometry", "collision"), "field.geometry", choices=GEOMETRY_SOURCES)
    spec = FieldSpec(enabled, gamma, eta0, eta_min, f_max, exact, meshes, geometry)
    raw: Raw = {"enabled": enabled, "gamma": gamma, "eta0": eta0, "eta_min": eta_min}
    if f_max is not None:
        raw["f_max"] = f_max
    raw["exact_gradient"] = exact
    raw["meshes"] = meshes
    raw["geometry"] = geometry
    return spec, raw


def external_force(c: Checker, value: object) -> tuple[ExternalForceSpec, Raw]:
    """``[external_force]``: a force at the tip, unmeasured unless ``measured = true``."""
    d = c.table(value, "external_force", EXTERNAL_FORCE)
    force = c.trajectory(d["force"], "external_force.force", length=3, length_text=XYZ)
    measured = c.boolean(d.get("measured", False), "external_force.measured")
    return ExternalForceSpec(force, measured), {"force": list(d["force"]), "measured": measured}


def sim(c: Checker, value: object, rate_hz: float) -> tuple[SimSpec, Raw]:
    """``[sim]``; ``dt`` >= 1 us divides the control period ``1 / rate_hz`` [s] in at most
    :data:`~.limits.MAX_SUBSTEPS` steps."""
    d = c.table(value, "sim", SIM)
    period = 1.0 / rate_hz
    dt = c.number(d.get("dt", period), "sim.dt", minimum=MIN_DT)
    substeps = round(period / dt)
    if substeps < 1 or abs(substeps * dt - period) > _DT_TOLERANCE * period:
        raise c.fail(
            "sim.dt",
            f"found {dt!r}, which does not divide the control period 1/controller.rate_hz = "
            f"{period!r} s; expected the period divided by a whole number (such as {period!r}, "
            f"{period / 2!r} or {period / 10!r})",
        )
    if substeps > MAX_SUBSTEPS:
        raise c.fail(
            "sim.dt",
            f"found {dt!r}, which makes {substeps} plant steps per control period "
            f"1/controller.rate_hz = {period!r} s, more than the limit of {MAX_SUBSTEPS}; "
            f"expected sim.dt >= {period / MAX_SUBSTEPS!r} s",
        )
    log_every = c.integer(d.get("log_every", 10), "sim.log_every", minimum=1, maximum=MAX_TICKS)
    dynamics = c.string(
        d.get("joint_dynamics", "none"), "sim.joint_dynamics", choices=_JOINT_DYNAMICS
    )
    plant = c.string(d.get("plant", PLANTS[0]), "sim.plant", choices=PLANTS)
    raw = {"dt": dt, "log_every": log_every, "joint_dynamics": dynamics, "plant": plant}
    return SimSpec(dt, log_every, substeps, dynamics, plant), raw


def joint_limits(c: Checker, value: object) -> tuple[JointLimitsSpec, Raw]:
    """``[joint_limits]``: the null-space repulsion from the joint limits (off by default)."""
    d = c.table(value, "joint_limits", JOINT_LIMITS)
    default = JointLimitsSpec()
    enabled = c.boolean(d.get("enabled", default.enabled), "joint_limits.enabled")
    margin = c.number(
        d.get("margin", default.margin), "joint_limits.margin", minimum=0.0, strict=True
    )
    gain = c.number(
        d.get("gain", default.gain),
        "joint_limits.gain",
        minimum=0.0,
        maximum=GAIN_MAX,
        inclusive_maximum=True,
        maximum_text=f"{GAIN_MAX:g} [N m] (the bound of every gain)",
    )
    spec = JointLimitsSpec(enabled, margin, gain)
    return spec, {"enabled": enabled, "margin": margin, "gain": gain}


def metrics(c: Checker, value: object) -> tuple[MetricsSpec, Raw]:
    """``[metrics]``: the settle time [s]."""
    d = c.table(value, "metrics", METRICS)
    settle = c.number(d.get("settle_time", 2.0), "metrics.settle_time", minimum=0.0)
    return MetricsSpec(settle), {"settle_time": settle}
