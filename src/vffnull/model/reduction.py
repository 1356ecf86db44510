"""A model made fit for Pinocchio's reduction (``pin.buildReducedModel``), which looks frames
up by name and refuses two frames of one name."""

from __future__ import annotations

from collections.abc import Sequence

import pinocchio as pin

__all__ = ["joints_renamed_apart"]


def joints_renamed_apart(full: pin.Model, to_lock: Sequence[int]) -> pin.Model:
    """``full``, or a copy in which no joint frame shares a link's name.

    Pinocchio's reduction looks frames up by name and refuses two frames of one name
    ("Several frames match"): a locked joint that has a link's name (so100's "gripper")
    becomes a fixed frame of that name, and a fixed joint named like its child link (b1-z1's
    "gripperStator") already is one. Such joints (and their frames) are named ``NAME#joint``
    in the copy; the links keep their names.
    """
    links = {f.name for f in full.frames if f.type == pin.FrameType.BODY}
    clashes = [j for j in to_lock if full.names[j] in links]
    fixed = [
        k
        for k, f in enumerate(full.frames)
        if f.type == pin.FrameType.FIXED_JOINT and f.name in links
    ]
    if not clashes and not fixed:
        return full
    model = pin.Model(full)
    for j in clashes:
        name = full.names[j]
        model.names[j] = f"{name}#joint"
        for k in range(len(model.frames)):
            frame = model.frames[k]
            if frame.name == name and frame.type == pin.FrameType.JOINT:
                frame.name = f"{name}#joint"
                model.frames[k] = frame
    for k in fixed:
        frame = model.frames[k]
        frame.name = f"{frame.name}#joint"
        model.frames[k] = frame
    return model
