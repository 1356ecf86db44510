"""The kinematic chains of a full Pinocchio model: the frame a user names, the joints from the
root to it, the default tip, and the mimic joints a controlled chain may not hold.

Mimic joints (``<mimic joint="master" multiplier="k" offset="c"/>``: q = k q_master + c) are
read by :mod:`vffnull.model.description`. Pinocchio's URDF parser can build them as such
(``buildModelFromUrdf(..., mimic=True)`` since Pinocchio 3.4); vffnull builds every joint as an
independent one instead and holds the relation itself where it can: a locked mimic joint is
locked where its master puts it, a mimic joint on the controlled chain is refused (the
controller, its Jacobians and its null space count one independent coordinate per joint),
unless the user locks it.
"""

from __future__ import annotations

import difflib
import shlex
from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pinocchio as pin

from vffnull.errors import ModelError
from vffnull.model.description import MimicJoint

__all__ = [
    "CLOSE_NAMES",
    "compute_chain",
    "default_tip",
    "find_frame",
    "mimic_locked_value",
    "mimic_on_chain",
]

CLOSE_NAMES = 5
"""Most frame names an unknown-frame message suggests."""


# when a link and a joint share a name (so100's "gripper"), the tip is the link's frame
_FRAME_PREFERENCE = (pin.FrameType.BODY, pin.FrameType.FIXED_JOINT, pin.FrameType.OP_FRAME)


def frame_index(model: pin.Model, name: str) -> int:
    """The index of the frame ``name`` of ``model`` (which has one): when several frames
    share the name, the body (link) frame, else a fixed-joint or operational frame, else the
    first (Pinocchio's ``getFrameId`` refuses the ambiguity)."""
    matches = [k for k, f in enumerate(model.frames) if f.name == name]
    for kind in _FRAME_PREFERENCE:
        for k in matches:
            if model.frames[k].type == kind:
                return k
    return matches[0]


def find_frame(full: pin.Model, name: str, path: Path, source: str) -> int:
    """The index of frame ``name`` of ``full``.

    Args:
        full: The model.
        name: The frame's name.
        path: The URDF file, for messages.
        source: What the user named the robot by (a path or a robot name), for the hint.

    Raises:
        ModelError: No such frame; the message gives a few close names (else the last
            links), the number of the others, and the command that lists them all
            (``argument="tip"``).
    """
    names = [f.name for f in full.frames][1:]  # not the universe
    if name in names:
        return frame_index(full, name)
    close = difflib.get_close_matches(name, names, n=CLOSE_NAMES, cutoff=0.5)
    others = len(names) - len(close)
    if close:
        hint = f"close names: {', '.join(close)} ({others} other frames)"
    else:  # the last links are the likeliest tips
        links = [f.name for f in full.frames if f.type == pin.FrameType.BODY][::-1]
        shown = links[:CLOSE_NAMES]
        hint = (
            f"no close name; links near the end: {', '.join(shown)} "
            f"({len(names) - len(shown)} other frames)"
        )
    raise ModelError(
        f"{path}: no frame named {name!r}; {hint}; `vffnull inspect {shlex.quote(source)}` "
        "lists them all",
        argument="tip",
    )


def compute_chain(full: pin.Model, frame_id: int) -> list[int]:
    """The joints from the root to frame ``frame_id``, root first (joint indices of ``full``)."""
    chain: list[int] = []
    jid = full.frames[frame_id].parentJoint
    while jid > 0:
        chain.append(int(jid))
        jid = full.parents[jid]
    chain.reverse()
    return chain


def default_tip(full: pin.Model, mimics: Mapping[str, MimicJoint]) -> str | None:
    """The link at the end of the longest moving chain: a tip for a robot given without one.

    The chain's length is its number of moving joints; chains through a mimic joint are left
    out (they are refused, see :func:`mimic_on_chain`), and so are chains whose last moving
    joint moves no mass (romeo_laas_small's massless grippers: their mass matrix is singular,
    see :func:`vffnull.model.robot.load_robot`). Of equally long chains, the last link in the
    URDF's order is taken.

    Returns:
        The body frame's name, or None when no link moves.
    """
    data = full.createData()
    pin.crba(full, data, pin.neutral(full))  # (data.Ycrb: each joint's subtree inertia)
    best: tuple[int, str] | None = None
    for k, frame in enumerate(full.frames):
        if frame.type != pin.FrameType.BODY:
            continue
        chain = compute_chain(full, k)
        if any(full.names[j] in mimics for j in chain):
            continue
        moving = [j for j in chain if full.joints[j].nv > 0]
        if not moving or not data.Ycrb[moving[-1]].mass > 0.0:
            continue
        if best is None or len(moving) >= best[0]:
            best = (len(moving), frame.name)
    return None if best is None else best[1]


def mimic_on_chain(
    full: pin.Model,
    chain: list[int],
    mimics: Mapping[str, MimicJoint],
    locked: Mapping[str, float],
    path: Path,
    tip: str,
) -> list[int]:
    """The mimic joints of ``chain`` that the user locks (they are taken off the chain).

    Raises:
        ModelError: A mimic joint on the chain that is not locked: the message names it, its
            master, where the master is and what to do (``argument="tip"``).
    """
    on_chain = {full.names[j] for j in chain}
    taken = []
    for j in chain:
        name = full.names[j]
        if name not in mimics:
            continue
        if name in locked:
            taken.append(j)
            continue
        m = mimics[name]
        where = "also on the chain" if m.master in on_chain and m.master not in locked else "locked"
        joint_frame = full.getFrameId(name, pin.FrameType.JOINT)
        before = full.frames[full.frames[joint_frame].parentFrame].name
        raise ModelError(
            f"{path}: joint {name!r} on the chain to {tip!r} mimics joint {m.master!r}, which "
            f"is {where}; vffnull controls independent joints only: choose a tip before it "
            f"(such as {before!r}) "
            f"or lock it (--lock {name}=VALUE, or robot.locked in a scenario)",
            argument="tip",
        )
    return taken


def mimic_locked_value(
    full: pin.Model, q_ref: np.ndarray, mimic: MimicJoint, default: float
) -> float:
    """The value [rad] or [m] a locked mimic joint takes from its master's value in ``q_ref``
    (``default`` when the master is not a one-coordinate joint of ``full``)."""
    if not full.existJointName(mimic.master):
        return default
    jmodel = full.joints[full.getJointId(mimic.master)]
    if jmodel.nq == 1:
        master = float(q_ref[jmodel.idx_q])
    elif jmodel.nq == 2:  # continuous: (cos, sin)
        master = float(np.arctan2(q_ref[jmodel.idx_q + 1], q_ref[jmodel.idx_q]))
    else:
        return default
    return mimic.multiplier * master + mimic.offset
