"""A controllable robot model: a Pinocchio model reduced to the chain from the root to a tip.

The user names a URDF (or a robot of example-robot-data) and a tip frame; the joints from the
root to that frame are the controlled chain, every other joint is locked
(``pin.buildReducedModel``). The collision geometry of the controlled links is kept for the
distance queries of the force field, the visual geometry for the viewer.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from vffnull.errors import ModelError, StateError
from vffnull.model.chains import (
    compute_chain,
    find_frame,
    frame_index,
    mimic_locked_value,
    mimic_on_chain,
)
from vffnull.model.description import MimicJoint, unique_folders
from vffnull.model.example_robots import find_example_robot
from vffnull.model.joints import JointInfo, describe_joint
from vffnull.model.load_arguments import check_load_arguments
from vffnull.model.meshes import prepare_collision_geometry
from vffnull.model.reduction import joints_renamed_apart
from vffnull.model.robot_checks import (
    check_locked_value,
    check_mass_matrix,
    check_task_directions,
)
from vffnull.model.state import check_vector
from vffnull.model.task import Task
from vffnull.resources import find_shipped_robot

__all__ = ["Robot", "load_robot", "resolve_urdf"]


@dataclass(frozen=True)
class Robot:
    """A fixed-base serial chain controlled at a tip frame.

    Attributes:
        name: The robot's name (URDF ``<robot name>``).
        urdf: The URDF file it was built from.
        model: The reduced Pinocchio model: only the controlled chain moves.
        collision_model: Collision geometry of the reduced model (all links, including the
            fixed base); the field uses the objects of the controlled links.
        visual_model: Visual geometry of the reduced model (for the viewer).
        tip: The tip frame's name.
        tip_id: The tip frame's index in ``model``.
        task: The controlled tip position components.
        joints: The controlled joints in chain order.
        locked: The locked joints and the values they were locked at ([rad] or [m]).
        package_dirs: Folders used to resolve ``package://`` mesh paths.
    """

    name: str
    urdf: Path
    model: pin.Model
    collision_model: pin.GeometryModel
    visual_model: pin.GeometryModel
    tip: str
    tip_id: int
    task: Task
    joints: tuple[JointInfo, ...]
    locked: Mapping[str, float]
    package_dirs: tuple[Path, ...] = field(default=())

    @property
    def nq(self) -> int:
        """Configuration dimension (continuous joints take 2 entries)."""
        return int(self.model.nq)

    @property
    def nv(self) -> int:
        """Velocity dimension n: the number of controlled joints."""
        return int(self.model.nv)

    @property
    def redundancy(self) -> int:
        """r = n - m, the dimension of the task's null space."""
        return self.nv - self.task.dim

    @property
    def joint_names(self) -> tuple[str, ...]:
        """The controlled joints' names in chain order."""
        return tuple(j.name for j in self.joints)

    def neutral(self) -> np.ndarray:
        """The neutral configuration, shape (nq,)."""
        return np.asarray(pin.neutral(self.model))

    def configuration(self, values: Sequence[float] | np.ndarray, what: str = "q") -> np.ndarray:
        """Convert one number per controlled joint to a Pinocchio configuration.

        Args:
            values: One angle [rad] per revolute or continuous joint, one length [m] per
                prismatic joint, in chain order; shape (n,).
            what: Name of the quantity, for error messages.

        Returns:
            The configuration, shape (nq,).

        Raises:
            StateError: Wrong length or non-finite values.
        """
        arr = check_vector(values, self.nv, what, unit="one value per controlled joint")
        q = np.zeros(self.nq)
        for joint, value in zip(self.joints, arr, strict=True):
            if joint.kind == "continuous":
                q[joint.idx_q : joint.idx_q + 2] = (np.cos(value), np.sin(value))
            else:
                q[joint.idx_q] = value
        return q

    def joint_values(self, q: np.ndarray) -> np.ndarray:
        """The inverse of :meth:`configuration`: one angle or length per joint, shape (n,).

        Continuous joints' angles are returned in (-pi, pi].

        Raises:
            StateError: q is not of shape (nq,).
        """
        if np.shape(q) != (self.nq,):
            raise StateError(f"q must have nq = {self.nq} entries, got shape {np.shape(q)}")
        if self._q_is_joint_values:
            return np.array(q, dtype=float)
        out = np.empty(self.nv)
        for k, joint in enumerate(self.joints):
            if joint.kind == "continuous":
                out[k] = np.arctan2(q[joint.idx_q + 1], q[joint.idx_q])
            else:
                out[k] = q[joint.idx_q]
        return out

    @cached_property
    def _q_is_joint_values(self) -> bool:
        """Whether q holds the joint values themselves, in chain order (no continuous joint)."""
        return all(j.kind != "continuous" and j.idx_q == k for k, j in enumerate(self.joints))

    def random_configuration(self, rng: np.random.Generator, spread: float = np.pi) -> np.ndarray:
        """A random configuration inside the joint limits (or within +-spread [rad])."""
        values = []
        for joint in self.joints:
            lo, hi = joint.lower, joint.upper
            if not np.isfinite(lo) or not np.isfinite(hi):
                lo, hi = -spread, spread
            values.append(rng.uniform(lo, hi))
        return self.configuration(values)

    def link_geometries(self) -> dict[str, list[int]]:
        """Collision objects of the controlled links, grouped by link (body frame) name.

        Returns:
            Link name -> indices in ``collision_model.geometryObjects``, in chain order.
            Objects fixed to the base (parent joint 0) are not controlled and are left out.
        """
        groups: dict[str, list[int]] = {}
        order = sorted(
            range(len(self.collision_model.geometryObjects)),
            key=lambda k: self.collision_model.geometryObjects[k].parentJoint,
        )
        for k in order:
            obj = self.collision_model.geometryObjects[k]
            if obj.parentJoint == 0:
                continue
            link = self.model.frames[obj.parentFrame].name
            groups.setdefault(link, []).append(k)
        return groups


def resolve_urdf(
    source: str | os.PathLike[str], package_dirs: Sequence[str | os.PathLike[str]] = ()
) -> tuple[Path, list[Path]]:
    """The URDF file of a path or a robot name, and its package folders.

    Args:
        source: A URDF path, or a robot name: one that vffnull ships (``planar_4dof``, see
            :mod:`vffnull.resources`), else one of example-robot-data.
        package_dirs: Extra folders for ``package://`` mesh paths (searched first).

    Returns:
        The URDF's absolute path and the folders to resolve its mesh paths: the given ones,
        the URDF's folder and its three parents, and example-robot-data's ``share`` folder.

    Raises:
        ModelError: An unknown robot name (the message lists close names).
    """
    text = os.fspath(source)
    dirs = [Path(p).resolve() for p in package_dirs]
    path = Path(text)
    # (a folder is never a URDF: a folder "panda" in the current folder, such as a run's
    # output, does not shadow the robot of that name)
    shipped = None if path.is_file() else find_shipped_robot(text)
    if shipped is not None:
        path = shipped
    if path.suffix.lower() in (".urdf", ".xml") or path.is_file() or os.sep in text:
        path = path.resolve()
        dirs += list(path.parents)[:4]  # (its folder and three parents)
        try:
            from vffnull.model.example_robots import robots_folder

            dirs.append(robots_folder().parent.parent)
        except ModelError:
            pass
    else:
        example = find_example_robot(text)
        path = example.urdf
        dirs.append(example.package_dir)
    return path, dirs


def load_robot(
    source: str | os.PathLike[str],
    tip: str,
    task: str | Task,
    *,
    locked: Mapping[str, float] | None = None,
    package_dirs: Sequence[str | os.PathLike[str]] = (),
    warn_missing_collision: bool = True,
) -> Robot:
    """Build a :class:`Robot` from a URDF path or an example-robot-data name.

    Args:
        source: A URDF file path, or the name of a robot that example-robot-data ships
            (the stem of its URDF, e.g. ``"panda"``).
        tip: The tip frame; the joints from the root to it are the controlled chain.
        task: The controlled tip position components in the world frame, e.g. ``"xy"``.
        locked: Values for joints off the chain ([rad] or [m]); the others are locked at their
            neutral value.
        package_dirs: Extra folders for ``package://`` mesh paths.
        warn_missing_collision: Warn of moving links with visual but no collision geometry
            (False when the field measures the visual meshes, ``field.geometry = "visual"``).

    Returns:
        The reduced, validated robot model.

    Raises:
        ModelError: Missing or malformed file, unknown robot, unknown tip frame or locked joint,
            unsupported joint, floating base, a chain that is not redundant for the task, or a
            singular mass matrix.
    """
    from vffnull.model.urdf_checks import check_urdf, read_urdf

    check_load_arguments(source, tip, locked, package_dirs)
    the_task = task if isinstance(task, Task) else Task.parse(task)
    path, found_dirs = resolve_urdf(source, package_dirs)
    dirs = unique_folders(found_dirs)
    description = check_urdf(path, dirs)
    full, collision, visual = read_urdf(path, dirs, description)
    parts = _Parts(
        full, collision, visual, path, os.fspath(source), description.mimics,
        description.joint_types,
    )  # fmt: skip
    return _reduce(parts, tip, the_task, dict(locked or {}), dirs, warn_missing_collision)


class _Parts(NamedTuple):
    """The full model of a URDF and what is needed to reduce it."""

    full: pin.Model
    collision: pin.GeometryModel
    visual: pin.GeometryModel
    path: Path
    source: str
    mimics: Mapping[str, MimicJoint]
    joint_types: Mapping[str, str] = {}


def _reduce(
    parts: _Parts,
    tip: str,
    task: Task,
    locked_values: dict[str, float],
    dirs: list[Path],
    warn_missing_collision: bool = True,
) -> Robot:
    full, path = parts.full, parts.path
    tip_frame = find_frame(full, tip, path, parts.source)
    for jid in range(1, full.njoints):
        kind = full.joints[jid].shortname()
        if "FreeFlyer" in kind or "Planar" in kind or "Spherical" in kind:
            raise ModelError(
                f"{path}: joint {full.names[jid]!r} is a {kind}: vffnull controls fixed-base "
                "serial arms with revolute, continuous and prismatic joints"
            )
    joint_names = list(full.names)[1:]
    for name in locked_values:
        if name not in joint_names and parts.joint_types.get(name) == "fixed":
            raise ModelError(
                f"{path}: cannot lock joint {name!r}: it is a fixed joint in the URDF (it never "
                "moves: leave it out)",
                argument="locked",
            )
        if name not in joint_names:
            raise ModelError(
                f"{path}: cannot lock joint {name!r}: no such joint; "
                f"joints: {', '.join(joint_names)}",
                argument="locked",
            )
    chain = compute_chain(full, tip_frame)
    taken = mimic_on_chain(full, chain, parts.mimics, locked_values, path, tip)
    # a locked joint of the chain is taken off it too (fixed at its value, as one off the chain)
    chain = [j for j in chain if j not in taken and full.names[j] not in locked_values]
    q_ref = pin.neutral(full)
    to_lock = [j for j in range(1, full.njoints) if j not in chain]
    locked_report: dict[str, float] = {}
    # mimic joints last: a locked mimic joint the user gives no value follows its master
    for j in sorted(to_lock, key=lambda j: full.names[j] in parts.mimics):
        name = full.names[j]
        jmodel = full.joints[j]
        value = float(locked_values.get(name, q_ref[jmodel.idx_q] if jmodel.nq == 1 else 0.0))
        if name in locked_values and jmodel.nq == 1:
            check_locked_value(full, j, value, path)
        if name in parts.mimics and name not in locked_values:
            value = mimic_locked_value(full, q_ref, parts.mimics[name], value)
        if jmodel.nq == 2:  # continuous
            q_ref[jmodel.idx_q : jmodel.idx_q + 2] = (np.cos(value), np.sin(value))
        else:
            q_ref[jmodel.idx_q] = value
        locked_report[name] = value
    locked_report = {full.names[j]: locked_report[full.names[j]] for j in to_lock}
    collision, visual = parts.collision, parts.visual
    if to_lock:
        try:
            model, (collision_r, visual_r) = pin.buildReducedModel(
                joints_renamed_apart(full, to_lock), [collision, visual], to_lock, q_ref
            )
        except ValueError as exc:
            raise ModelError(
                f"{path}: Pinocchio cannot lock the joints off the chain to {tip!r}: {exc}; "
                "choose another tip",
                argument="tip",
            ) from None
    else:
        model, collision_r, visual_r = full, collision, visual
    if model.nv == 0:
        raise ModelError(
            f"{path}: the chain from the root to {tip!r} has no moving joint", argument="tip"
        )
    if model.nv <= task.dim:
        raise ModelError(
            f"{path}: the chain to {tip!r} has n = {model.nv} joints, task {task.axes!r} has "
            f"m = {task.dim} components: not redundant (need n > m); choose a longer chain "
            "or fewer task components",
            argument="tip",
        )
    prepare_collision_geometry(model, collision_r, visual_r, path, warn=warn_missing_collision)
    joints = tuple(describe_joint(model, j) for j in range(1, model.njoints))
    robot = Robot(
        name=model.name or path.stem,
        urdf=path,
        model=model,
        collision_model=collision_r,
        visual_model=visual_r,
        tip=tip,
        tip_id=frame_index(model, tip),
        task=task,
        joints=joints,
        locked=locked_report,
        package_dirs=tuple(dirs),
    )
    rng = np.random.default_rng(0)  # (seeded: the same configurations every time)
    configurations = [robot.neutral()] + [robot.random_configuration(rng) for _ in range(3)]
    check_mass_matrix(robot.model, robot.tip, configurations, path)
    check_task_directions(robot.model, robot.tip, robot.tip_id, task, configurations, path)
    return robot
