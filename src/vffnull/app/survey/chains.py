"""The arm chains of a URDF: the chains a survey controls (:func:`compute_arm_chains`).

A URDF's moving joints form a tree. Each path from the root to a leaf is a candidate chain,
cut before its first joint that is a mimic joint or whose name says it is no arm joint
(:data:`NOT_ARM`: fingers, grippers, legs, heads, wheels); what is left is an arm chain when it
holds at least 4 moving joints (redundant for a tip position, m = 3) and it is not the start of
a longer one. Its tip is the deepest link fixed to its last joint (``panda_hand``, not
``panda_link7``). Robots made of fingers only (a hand's root is a ``palm`` or ``hand`` link)
have none.
"""

from __future__ import annotations

import os
import re
from collections.abc import Sequence
from typing import NamedTuple

import pinocchio as pin

from vffnull.model.robot import resolve_urdf
from vffnull.model.urdf_checks import check_urdf, read_urdf_model

__all__ = ["MIN_JOINTS", "NOT_ARM", "ArmChain", "compute_arm_chains"]

#: joint names that end an arm chain (case-insensitive search)
NOT_ARM = re.compile(
    r"finger|thumb|gripper|knuckle|hand|leg|hip|knee|ankle|foot|thigh|calf|shank|"
    r"HAA|HFE|KFE|head|neck|cervical|wheel|caster|prop|rotor",
    re.IGNORECASE,
)
#: the fewest moving joints of an arm chain (a tip position task has m = 3)
MIN_JOINTS = 4
_HAND_ROOT = re.compile(r"palm|hand", re.IGNORECASE)
_NOT_TIP = re.compile(
    r"finger|thumb|knuckle|tip|led|camera|sensor|accelerometer|motor", re.IGNORECASE
)


class ArmChain(NamedTuple):
    """One arm chain of a robot.

    Attributes:
        robot: The robot as the user named it (a name or a URDF path).
        tip: The tip frame.
        joints: The chain's joint names, root first.
        label: ``robot`` when the robot has one arm chain, else ``robot:tip``.
    """

    robot: str
    tip: str
    joints: tuple[str, ...]
    label: str

    @property
    def n(self) -> int:
        """The number of joints of the chain."""
        return len(self.joints)


def _children(full: pin.Model) -> dict[int, list[int]]:
    out: dict[int, list[int]] = {j: [] for j in range(full.njoints)}
    for j in range(1, full.njoints):
        out[full.parents[j]].append(j)
    return out


def _tip_frame(full: pin.Model, joint: int) -> str:
    """The deepest body frame fixed to ``joint`` whose name no other frame has, a finger's
    or a marker's last."""

    def depth(k: int) -> int:
        d = 0
        while k > 0:
            k = full.frames[k].parentFrame
            d += 1
        return d

    count: dict[str, int] = {}
    for f in full.frames:
        count[f.name] = count.get(f.name, 0) + 1
    # (a name two frames share cannot name the tip)
    bodies = [
        k
        for k, f in enumerate(full.frames)
        if f.type == pin.FrameType.BODY and f.parentJoint == joint and count[f.name] == 1
    ]
    if not bodies:
        bodies = [
            k for k, f in enumerate(full.frames) if f.parentJoint == joint and count[f.name] == 1
        ]
    best = max(bodies, key=lambda k: (not _NOT_TIP.search(full.frames[k].name), depth(k)))
    return str(full.frames[best].name)


def compute_arm_chains(
    source: str | os.PathLike[str], package_dirs: Sequence[str | os.PathLike[str]] = ()
) -> list[ArmChain]:
    """The arm chains of a robot (see the module docstring), in the URDF's order.

    Args:
        source: A URDF path or a robot name (shipped or of example-robot-data).
        package_dirs: Extra folders for mesh paths.

    Raises:
        ModelError: Unknown robot, or a URDF its checks refuse.
    """
    path, dirs = resolve_urdf(source, package_dirs)
    mimics = check_urdf(path, dirs, warn=False).mimics  # (load_robot warns)
    full = read_urdf_model(path)
    children = _children(full)
    chains: list[tuple[int, ...]] = []
    stack = [0]
    while stack:
        j = stack.pop()
        if children[j]:
            stack.extend(reversed(children[j]))
            continue
        path_j = []
        while j > 0:
            path_j.append(j)
            j = full.parents[j]
        cut: list[int] = []
        for k in reversed(path_j):
            name = full.names[k]
            if NOT_ARM.search(name) or name in mimics or full.joints[k].nv == 0:
                break
            cut.append(k)
        if len(cut) >= MIN_JOINTS and tuple(cut) not in chains:
            chains.append(tuple(cut))
    chains = [c for c in chains if not any(o != c and o[: len(c)] == c for o in chains)]
    root = full.frames[1].name if len(full.frames) > 1 else ""
    if _HAND_ROOT.search(root):
        return []
    name = os.fspath(source)
    out = []
    for c in chains:
        tip = _tip_frame(full, c[-1])
        label = name if len(chains) == 1 else f"{name}:{tip}"
        out.append(ArmChain(name, tip, tuple(full.names[k] for k in c), label))
    return out
