"""The MuJoCo model of a robot: its URDF as MuJoCo compiles it, and how MuJoCo's coordinates map
to Pinocchio's.

The URDF is the robot's own (:attr:`vffnull.model.robot.Robot.urdf`), changed in three ways
before MuJoCo reads it (:func:`compute_mujoco_urdf`):

- every ``<visual>`` and ``<collision>`` is dropped: only the inertias matter for the dynamics,
  MuJoCo cannot read some mesh formats (Collada ``.dae``), and without geometry there is no
  contact (nor is there in Pinocchio's plant); a link without ``<inertial>`` is massless in both;
- every locked joint (off the chain to the tip, :attr:`~vffnull.model.robot.Robot.locked`)
  becomes a fixed joint whose origin includes its locked value: the same rigid body that
  Pinocchio's reduced model fuses, so MuJoCo's joints are exactly the controlled joints;
- the compiler keeps fixed links as bodies of their own (``fusestatic="false"``) and takes no
  inertia from geometry (``inertiafromgeom="false"``);
- the ``<inertial>`` of a static link (one that no controlled joint moves: the base and what
  is fixed or locked to it) is dropped: it adds nothing to the dynamics of the controlled
  joints, and MuJoCo refuses inertias that Pinocchio takes (tiago's antennas, pr2's sensor
  mount: not positive definite).

:class:`JointMap` resolves the joints by name once: Pinocchio's q (nq, with (cos, sin) for a
continuous joint) and v (nv) against MuJoCo's qpos (one angle per hinge) and qvel.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from typing import Any, NamedTuple

import numpy as np
import pinocchio as pin

from vffnull.errors import ModelError
from vffnull.model.robot import Robot

__all__ = ["JointMap", "compute_mujoco_urdf"]

#: the children of a URDF joint that a fixed joint does not have
_MOVING_TAGS = ("axis", "limit", "dynamics", "mimic", "calibration", "safety_controller")


def _floats(text: str | None, default: tuple[float, float, float]) -> np.ndarray:
    return np.array([float(x) for x in text.split()] if text else default, dtype=float)


def _locked_origin(joint: ET.Element, value: float) -> tuple[str, str]:
    """(xyz, rpy) of the fixed joint that stands for ``joint`` locked at ``value``."""
    origin = joint.find("origin")
    xyz = _floats(origin.get("xyz") if origin is not None else None, (0.0, 0.0, 0.0))
    rpy = _floats(origin.get("rpy") if origin is not None else None, (0.0, 0.0, 0.0))
    axis_el = joint.find("axis")
    axis = _floats(axis_el.get("xyz") if axis_el is not None else None, (1.0, 0.0, 0.0))
    axis = axis / np.linalg.norm(axis)
    placement = pin.SE3(pin.rpy.rpyToMatrix(*rpy), xyz)
    if joint.get("type") == "prismatic":
        motion = pin.SE3(np.eye(3), value * axis)
    else:  # revolute or continuous
        motion = pin.SE3(pin.AngleAxis(value, axis).matrix(), np.zeros(3))
    fixed = placement * motion
    rpy_fixed = pin.rpy.matrixToRpy(fixed.rotation)
    return " ".join(map(repr, map(float, fixed.translation))), " ".join(
        map(repr, map(float, rpy_fixed))
    )


def _moving_links(root: ET.Element, controlled: set[str]) -> set[str]:
    """The links of a URDF that a joint of ``controlled`` moves (their path to the root crosses
    one)."""
    parent: dict[str, tuple[str, str]] = {}  # child link: (joint name, parent link)
    for element in root.iter("joint"):
        child, up = element.find("child"), element.find("parent")
        if child is not None and up is not None:
            parent[child.get("link", "")] = (element.get("name", ""), up.get("link", ""))
    moving: set[str] = set()
    for link in parent:
        seen: set[str] = set()
        node = link
        while node in parent and node not in seen:  # (a malformed loop ends the walk)
            seen.add(node)
            joint, node = parent[node]
            if joint in controlled:
                moving.add(link)
                break
    return moving


def compute_mujoco_urdf(robot: Robot) -> str:
    """The URDF text of the robot's MuJoCo plant (module docstring: what changes).

    Raises:
        ModelError: The URDF cannot be read.
    """
    try:
        root = ET.parse(robot.urdf).getroot()
    except (OSError, ET.ParseError) as exc:
        raise ModelError(f"{robot.urdf}: cannot read the URDF for MuJoCo: {exc}") from exc
    moving = _moving_links(root, set(robot.joint_names))
    for link in root.iter("link"):
        for tag in ("visual", "collision"):
            for element in link.findall(tag):
                link.remove(element)
        if link.get("name") not in moving:
            for element in link.findall("inertial"):
                link.remove(element)
    for joint in root.iter("joint"):
        name = joint.get("name", "")
        if name not in robot.locked or joint.get("type") == "fixed":
            continue
        xyz, rpy = _locked_origin(joint, float(robot.locked[name]))
        for tag in _MOVING_TAGS:
            for element in joint.findall(tag):
                joint.remove(element)
        for element in joint.findall("origin"):
            joint.remove(element)
        ET.SubElement(joint, "origin", xyz=xyz, rpy=rpy)
        joint.set("type", "fixed")
    mujoco_el = root.find("mujoco")
    if mujoco_el is None:
        mujoco_el = ET.SubElement(root, "mujoco")
    compiler = mujoco_el.find("compiler")
    if compiler is None:
        compiler = ET.SubElement(mujoco_el, "compiler")
    compiler.set("fusestatic", "false")
    compiler.set("inertiafromgeom", "false")
    compiler.set("discardvisual", "true")
    return ET.tostring(root, encoding="unicode")


class JointMap(NamedTuple):
    """Pinocchio's coordinates against MuJoCo's, resolved by joint name.

    Attributes:
        dof: MuJoCo's qvel index of each Pinocchio velocity entry, (nv,): qvel[dof] = v.
        q_pin: Pinocchio's q index of each joint with one configuration entry.
        q_mj: MuJoCo's qpos index of the same joints.
        c_pin: Pinocchio's q index of each continuous joint's cos (its sin follows).
        c_mj: MuJoCo's qpos index (the angle) of the same joints.
    """

    dof: np.ndarray
    q_pin: np.ndarray
    q_mj: np.ndarray
    c_pin: np.ndarray
    c_mj: np.ndarray

    @classmethod
    def build(cls, robot: Robot, model: Any, mujoco: Any) -> JointMap:
        """Map the robot's controlled joints to the MuJoCo model's joints by name.

        Raises:
            ModelError: The two sets of joint names differ (the message lists both), or a
                joint is a hinge in one and a slide in the other.
        """
        mj_names = [model.joint(i).name for i in range(model.njnt)]
        if sorted(mj_names) != sorted(robot.joint_names):
            raise ModelError(
                f"{robot.urdf}: MuJoCo's joints ({', '.join(mj_names)}) are not the controlled "
                f"joints ({', '.join(robot.joint_names)})"
            )
        hinge, slide = mujoco.mjtJoint.mjJNT_HINGE, mujoco.mjtJoint.mjJNT_SLIDE
        dof = np.empty(robot.nv, dtype=np.intp)
        q_pin, q_mj, c_pin, c_mj = [], [], [], []
        for joint in robot.joints:
            j = mj_names.index(joint.name)
            expected = slide if joint.kind == "prismatic" else hinge
            if model.jnt_type[j] != expected:
                raise ModelError(
                    f"{robot.urdf}: joint {joint.name!r} is {joint.kind} in Pinocchio but of "
                    f"MuJoCo type {mujoco.mjtJoint(model.jnt_type[j]).name}"
                )
            dof[joint.idx_v] = model.jnt_dofadr[j]
            if joint.kind == "continuous":
                c_pin.append(joint.idx_q)
                c_mj.append(model.jnt_qposadr[j])
            else:
                q_pin.append(joint.idx_q)
                q_mj.append(model.jnt_qposadr[j])
        ints = [np.array(x, dtype=np.intp) for x in (q_pin, q_mj, c_pin, c_mj)]
        return cls(dof, *ints)

    def to_qpos(self, q: np.ndarray, qpos: np.ndarray) -> None:
        """Write Pinocchio's q, (nq,), into MuJoCo's qpos in place."""
        qpos[self.q_mj] = q[self.q_pin]
        if len(self.c_pin):
            qpos[self.c_mj] = np.arctan2(q[self.c_pin + 1], q[self.c_pin])

    def from_qpos(self, qpos: np.ndarray, nq: int) -> np.ndarray:
        """Pinocchio's q, (nq,), of MuJoCo's qpos (a new array)."""
        q = np.empty(nq)
        q[self.q_pin] = qpos[self.q_mj]
        if len(self.c_pin):
            angle = qpos[self.c_mj]
            q[self.c_pin] = np.cos(angle)
            q[self.c_pin + 1] = np.sin(angle)
        return q
