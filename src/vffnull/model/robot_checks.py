"""Checks of a loaded robot that refuse a chain vffnull cannot control: a singular mass matrix,
a task direction that no joint can move the tip along, a joint locked beyond its limits."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pinocchio as pin

from vffnull.errors import ModelError
from vffnull.model.joints import describe_joint
from vffnull.model.task import Task

__all__ = [
    "TaskDirectionsError",
    "check_locked_value",
    "check_mass_matrix",
    "check_task_directions",
]


class TaskDirectionsError(ModelError):
    """A task direction that no joint of the chain moves the tip along.

    Attributes:
        moved: The world directions the chain does move the tip along (``"xy"``), in order.
    """

    def __init__(self, message: str, moved: str) -> None:
        super().__init__(message, argument="task")
        self.moved = moved


_MASS_RCOND = 1e-10
#: a singular value of the task Jacobian below this fraction of the largest is zero
_RANK_RCOND = 1e-9
_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


def check_mass_matrix(
    model: pin.Model, tip: str, configurations: Sequence[np.ndarray], path: Path
) -> None:
    """Raise if the mass matrix is singular at any of ``configurations`` (each (nq,)).

    Raises:
        ModelError: A body of negative mass (naming its links), or a singular mass matrix
            (naming the massless bodies, if any).
    """
    negative = [j for j in range(1, model.njoints) if model.inertias[j].mass < 0.0]
    if negative:
        j = negative[0]
        links = [
            f.name for f in model.frames if f.type == pin.FrameType.BODY and f.parentJoint == j
        ]
        raise ModelError(
            f"{path}: the body after joint {model.names[j]!r} (links {', '.join(links)}) has a "
            f"negative mass, {model.inertias[j].mass:.4g} kg; a URDF <mass value> must be >= 0"
        )
    data = model.createData()
    for q in configurations:
        M = pin.crba(model, data, q)
        M = np.triu(M) + np.triu(M, 1).T
        eig = np.linalg.eigvalsh(M)
        if eig[0] <= _MASS_RCOND * max(eig[-1], 1e-300):
            light = [
                model.names[j] for j in range(1, model.njoints) if model.inertias[j].mass <= 0.0
            ]
            detail = f"; massless bodies after joints: {', '.join(light)}" if light else ""
            raise ModelError(
                f"{path}: the mass matrix of the chain to {tip!r} is singular "
                f"(smallest eigenvalue {eig[0]:.3g}, largest {eig[-1]:.3g}){detail}; "
                "give every moving link a mass and an inertia"
            )


def check_task_directions(
    model: pin.Model,
    tip: str,
    tip_id: int,
    task: Task,
    configurations: Sequence[np.ndarray],
    path: Path,
) -> None:
    """Raise if the chain cannot move the tip along every task direction at any of
    ``configurations`` (a structural rank deficiency, such as z on a planar arm: the run would
    stop at its first step).

    Raises:
        TaskDirectionsError: Naming the task components the tip never moves along
            (``argument="task"``) and, in ``moved``, the directions it does move along.
    """
    data = model.createData()
    rows = list(task.rows)
    moved = np.zeros(3, dtype=bool)  # (along world x, y, z, the task's or not)
    full_rank = False
    for q in configurations:
        J = pin.computeFrameJacobian(model, data, q, tip_id, _LWA)[:3]
        scale = max(float(np.abs(J).max()), 1e-300)
        sv = np.linalg.svd(J[rows], compute_uv=False)
        full_rank = full_rank or bool(sv[-1] > _RANK_RCOND * scale)
        moved |= np.linalg.norm(J, axis=1) > _RANK_RCOND * scale
    if full_rank:
        return
    axes = task.axes
    still = [a for a in axes if not moved["xyz".index(a)]]
    what = (
        f"no joint of the chain moves the tip along {', '.join(still)}"
        if still
        else "the joints of the chain move the tip in fewer directions than the task has"
    )
    able = "".join(a for i, a in enumerate("xyz") if moved[i]) or "none"
    raise TaskDirectionsError(
        f"{path}: task {axes!r} on the chain to {tip!r}: {what} (the task Jacobian has "
        f"rank < {len(rows)} at every configuration tried); choose a task of the directions it "
        f"moves ({able!r}) or another tip",
        able if able != "none" else "",
    )


def check_locked_value(full: pin.Model, j: int, value: float, path: Path) -> None:
    """Refuse ``value`` [rad or m] given for joint ``j`` of ``full`` (the URDF's whole model,
    read from ``path``) to be locked at, when beyond its URDF position limits (a value in
    degrees, say).

    Raises:
        ModelError: The value is beyond the limits (the message names them and the unit).
    """
    info = describe_joint(full, j)
    if not info.lower <= info.upper or info.lower <= value <= info.upper:
        return  # (no limits: Pinocchio's bounds are then inverted or infinite)
    unit = "m" if info.kind == "prismatic" else "rad"
    raise ModelError(
        f"{path}: cannot lock joint {info.name!r} at {value:g} {unit}: its URDF limits are "
        f"[{info.lower:g}, {info.upper:g}] {unit}"
        + (" (angles are in rad, not degrees)" if unit == "rad" else ""),
        argument="locked",
    )
