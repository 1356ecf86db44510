"""What a loaded robot model is made of, for ``vffnull inspect``.

:func:`compute_inspection` collects, from a :class:`~vffnull.model.robot.Robot`: the chain
(joint names, kinds, axes, limits, configuration and velocity indices), nq and nv, the mass of
each moving body, the frames, the locked joints and their values, the task and its redundancy
r = n - m, and the collision links. :func:`format_inspection` turns that into a text report.
:func:`compute_default_tip` picks a tip for a robot given without one. The joint types and
mimic relations of the locked joints are read from the URDF by yourdfpy
(:mod:`vffnull.model.description`), as the URDF checks read them.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from vffnull.errors import ModelError
from vffnull.model.chains import default_tip
from vffnull.model.description import UrdfDescription, read_description
from vffnull.model.joints import POSITION_UNITS, JointInfo, model_efforts
from vffnull.model.robot import Robot, resolve_urdf

__all__ = [
    "BodyMass",
    "CollisionLink",
    "FrameInfo",
    "Inspection",
    "LockedJoint",
    "compute_default_tip",
    "compute_inspection",
    "format_inspection",
]


@dataclass(frozen=True)
class BodyMass:
    """The rigid body moved by one controlled joint.

    Attributes:
        joint: The joint's name.
        links: The URDF links of the body (the joint's child and the links fixed to it).
        mass: Its mass [kg] (``model.inertias``).
    """

    joint: str
    links: tuple[str, ...]
    mass: float


@dataclass(frozen=True)
class FrameInfo:
    """One frame of the reduced model.

    Attributes:
        name: The frame's name.
        type: Pinocchio's frame type (``BODY``, ``JOINT``, ``FIXED_JOINT``, ``OP_FRAME`` ...).
        parent_joint: The joint it moves with (``universe`` for frames fixed to the base).
    """

    name: str
    type: str
    parent_joint: str


@dataclass(frozen=True)
class LockedJoint:
    """A joint off the controlled chain, locked at a value.

    Attributes:
        name: The joint's name.
        value: The value it was locked at.
        unit: ``"rad"`` or ``"m"`` (empty when the joint's type could not be read).
        mimics: The joint it mimics in the URDF (its value was taken from that joint's when
            none was given), or empty.
    """

    name: str
    value: float
    unit: str
    mimics: str = ""


@dataclass(frozen=True)
class CollisionLink:
    """The collision geometry of one link.

    Attributes:
        name: The link's name.
        objects: Its number of collision geometry objects.
        moving: False for links fixed to the base (the field ignores them).
    """

    name: str
    objects: int
    moving: bool


@dataclass(frozen=True)
class Inspection:
    """A description of a robot model.

    Attributes:
        name: The robot's name.
        urdf: The URDF file.
        tip: The tip frame.
        task_axes: The controlled tip position components, e.g. ``"xy"``.
        m: The task dimension.
        nq: Configuration dimension.
        nv: Velocity dimension n (the number of controlled joints).
        redundancy: r = n - m.
        joints: The controlled chain in order.
        bodies: The mass of the body after each controlled joint.
        base_mass: The mass fixed to the base [kg] (it does not move).
        frames: All frames of the reduced model.
        locked: The locked joints.
        collision: The links with collision geometry, in chain order.
        efforts: Each joint's URDF effort limit [N m or N] (inf: none), in chain order.
        damping: Each joint's URDF damping [N m s/rad or N s/m].
        friction: Each joint's URDF friction [N m or N].
    """

    name: str
    urdf: Path
    tip: str
    task_axes: str
    m: int
    nq: int
    nv: int
    redundancy: int
    joints: tuple[JointInfo, ...]
    bodies: tuple[BodyMass, ...]
    base_mass: float
    frames: tuple[FrameInfo, ...]
    locked: tuple[LockedJoint, ...]
    collision: tuple[CollisionLink, ...]
    efforts: tuple[float, ...] = ()
    damping: tuple[float, ...] = ()
    friction: tuple[float, ...] = ()

    @property
    def moving_mass(self) -> float:
        """Total mass of the moving bodies [kg]."""
        return float(sum(b.mass for b in self.bodies))


def compute_inspection(robot: Robot) -> Inspection:
    """Describe ``robot``.

    Args:
        robot: A loaded robot.

    Returns:
        The description (see :class:`Inspection`).
    """
    model = robot.model
    frames = tuple(FrameInfo(f.name, f.type.name, model.names[f.parentJoint]) for f in model.frames)
    bodies = tuple(
        BodyMass(
            joint=model.names[j],
            links=tuple(
                f.name for f in model.frames if f.type == pin.FrameType.BODY and f.parentJoint == j
            ),
            mass=float(model.inertias[j].mass),
        )
        for j in range(1, model.njoints)
    )
    description = _description(robot.urdf)
    kinds = description.joint_types if description is not None else {}
    mimics = description.mimics if description is not None else {}
    locked = tuple(
        LockedJoint(
            name,
            float(value),
            POSITION_UNITS.get(kinds.get(name, ""), ""),
            mimics[name].master if name in mimics else "",
        )
        for name, value in robot.locked.items()
    )
    counts: dict[str, int] = {}
    moving: dict[str, bool] = {}
    objects = sorted(robot.collision_model.geometryObjects, key=lambda g: g.parentJoint)
    for obj in objects:
        link = model.frames[obj.parentFrame].name
        counts[link] = counts.get(link, 0) + 1
        moving[link] = obj.parentJoint != 0
    collision = tuple(CollisionLink(link, counts[link], moving[link]) for link in counts)
    return Inspection(
        name=robot.name,
        urdf=robot.urdf,
        tip=robot.tip,
        task_axes=robot.task.axes,
        m=robot.task.dim,
        nq=robot.nq,
        nv=robot.nv,
        redundancy=robot.redundancy,
        joints=tuple(robot.joints),
        bodies=bodies,
        base_mass=float(model.inertias[0].mass),
        frames=frames,
        locked=locked,
        collision=collision,
        efforts=tuple(float(x) for x in model_efforts(model)),
        damping=tuple(float(x) for x in model.damping),
        friction=tuple(float(x) for x in model.friction),
    )


def format_inspection(ins: Inspection) -> str:
    """A text report of an :class:`Inspection` (several sections, no trailing newline).

    Args:
        ins: The description.

    Returns:
        The report.
    """
    out = [
        f"robot {ins.name}  ({ins.urdf})",
        f"tip frame {ins.tip!r}, task {ins.task_axes!r}: m = {ins.m}, n = {ins.nv} joints, "
        f"redundancy r = n - m = {ins.redundancy}",
        f"nq = {ins.nq}, nv = {ins.nv}"
        + ("  (continuous joints take 2 configuration entries)" if ins.nq != ins.nv else ""),
        "",
        f"controlled chain ({len(ins.joints)} joints)",
    ]
    rows = [
        ["#", "joint", "kind", "axis (joint frame)", "lower", "upper", "unit", "idx_q", "idx_v"]
    ]
    for k, j in enumerate(ins.joints, start=1):
        rows.append(
            [
                str(k),
                j.name,
                j.kind,
                "(" + ", ".join(f"{a:.3g}" for a in j.axis) + ")",
                _limit(j.lower, math.ceil),
                _limit(j.upper, math.floor),
                POSITION_UNITS.get(j.kind, ""),
                str(j.idx_q) + (f"-{j.idx_q + j.nq - 1}" if j.nq > 1 else ""),
                str(j.idx_v),
            ]
        )
    out += _table(rows)
    out.append("  (limits rounded inward: a value shown is within the URDF's range)")
    if ins.efforts:
        out += [
            "",
            "URDF joint limits and dynamics (controller.torque_limit = 'urdf', "
            "sim.joint_dynamics = 'urdf')",
        ]
        rows = [
            ["joint", "effort [N m or N]", "damping [N m s/rad or N s/m]", "friction [N m or N]"]
        ]
        rows += [
            [j.name, _limit(ins.efforts[j.idx_v]), f"{ins.damping[j.idx_v]:.4g}",
             f"{ins.friction[j.idx_v]:.4g}"]
            for j in ins.joints
        ]  # fmt: skip
        out += _table(rows)
    out += [
        "",
        "link masses [kg] (one rigid body per joint: its child link and the links fixed to it)",
    ]
    rows = [["joint", "links", "mass"]]
    rows += [[b.joint, _links(b.links), f"{b.mass:.4g}"] for b in ins.bodies]
    out += _table(rows)
    out.append(f"  moving mass {ins.moving_mass:.4g} kg; fixed to the base {ins.base_mass:.4g} kg")
    out += ["", f"frames ({len(ins.frames)})"]
    rows = [["frame", "type", "moves with", ""]]
    rows += [
        [f.name, f.type, f.parent_joint, "tip" if f.name == ins.tip else ""] for f in ins.frames
    ]
    out += _table(rows)
    out += ["", f"locked joints ({len(ins.locked)})"]
    if ins.locked:
        mimic = any(lj.mimics for lj in ins.locked)
        rows = [["joint", "value", "mimics"][: 2 + mimic]]
        rows += [
            [lj.name, f"{lj.value:.6g} {lj.unit}".rstrip(), lj.mimics][: 2 + mimic]
            for lj in ins.locked
        ]
        out += _table(rows)
    else:
        out.append("  none: every joint of the URDF is on the controlled chain")
    n_objects = sum(c.objects for c in ins.collision)
    out += ["", f"collision links ({len(ins.collision)} links, {n_objects} geometry objects)"]
    if ins.collision:
        rows = [["link", "objects", ""]]
        rows += [
            [c.name, str(c.objects), "" if c.moving else "fixed to the base (ignored by the field)"]
            for c in ins.collision
        ]
        out += _table(rows)
    else:
        out.append("  none: the force field sees no link of this robot")
    return "\n".join(out)


def _links(links: Sequence[str], width: int = 60) -> str:
    """A body's links, as many named as fit in about ``width`` characters (a torso of 45
    links would widen the table to a thousand columns)."""
    if not links:
        return "-"
    named: list[str] = []
    for link in links:
        if named and len(", ".join([*named, link])) > width:
            break
        named.append(link)
    rest = len(links) - len(named)
    return ", ".join(named) + (f", ... ({rest} more)" if rest else "")


def _limit(value: float, toward: Callable[[float], float] | None = None) -> str:
    """A limit to 4 significant digits ("none" if not finite), rounded with ``toward``
    (math.ceil for a lower limit, math.floor for an upper one: inward) if given."""
    if not np.isfinite(value):
        return "none"
    shown = f"{value:.4g}"
    if toward is None or value == 0.0:
        return shown
    # (a value that 4 digits hold, or rounded inward already, is shown as it is: 0.3 stays
    # 0.3, not 0.2999 from an inexact division)
    if (toward is math.floor and float(shown) <= value) or (
        toward is math.ceil and float(shown) >= value
    ):
        return shown
    scale = 10.0 ** (math.floor(math.log10(abs(value))) - 3)
    return f"{toward(round(value / scale, 6)) * scale:.4g}"


def _table(rows: list[list[str]]) -> list[str]:
    """Left-aligned columns, indented by two spaces, a rule under the header."""
    widths = [max(len(row[k]) for row in rows) for k in range(len(rows[0]))]
    lines = [
        "  " + "  ".join(c.ljust(w) for c, w in zip(row, widths, strict=True)).rstrip()
        for row in rows
    ]
    lines.insert(1, "  " + "  ".join("-" * w for w in widths if w).rstrip())
    return lines


def _description(urdf: Path) -> UrdfDescription | None:
    """What yourdfpy reads of the URDF (None if it cannot be read again)."""
    try:
        return read_description(urdf, urdf.read_bytes(), ())
    except (OSError, KeyError, ValueError, TypeError, AttributeError):
        return None


def compute_default_tip(
    source: str | os.PathLike[str], package_dirs: Sequence[str | os.PathLike[str]] = ()
) -> str:
    """The tip ``vffnull inspect`` takes when given none: the link at the end of the longest
    moving chain that holds no mimic joint (:func:`vffnull.model.chains.default_tip`).

    Args:
        source: A URDF path or a robot name (as for :func:`~vffnull.model.robot.load_robot`).
        package_dirs: Extra folders for mesh paths.

    Raises:
        ModelError: The URDF is refused by its checks, or no link of it moves.
    """
    from vffnull.model.urdf_checks import check_urdf, read_urdf_model

    path, dirs = resolve_urdf(source, package_dirs)
    description = check_urdf(path, dirs, warn=False)  # (load_robot warns)
    tip = default_tip(read_urdf_model(path), description.mimics)
    if tip is None:
        raise ModelError(f"{path}: no link of this URDF moves; there is no chain to control")
    return tip
