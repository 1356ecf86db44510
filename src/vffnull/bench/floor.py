"""The floor of ``vffnull bench``: the Pinocchio and coal calls of a controller step, alone.

:func:`floor_calls` makes, at a recorded state, exactly the binding calls that
``Controller.step`` makes there (the algorithms, the distance queries and, optionally, the
reads of their results), so that timing it shows what the libraries cost without our code
around them; :func:`read_pairs` tells which results a step read. :func:`plant_floor_calls`
does the same for one RK4 step of the plant: with both, a simulated tick's library calls are
timed alone, which bounds the real-time factor that any code around them could reach.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from vffnull.control.controller import Controller
from vffnull.field import FieldResult, ForceField
from vffnull.field.pairs import ACTIVE
from vffnull.sim.plant import Plant

__all__ = ["BenchState", "floor_calls", "plant_floor_calls", "read_pairs"]

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


@dataclass(frozen=True)
class BenchState:
    """One recorded control tick: the arguments of ``Controller.step``."""

    t: float
    q: np.ndarray
    v: np.ndarray
    x_r: np.ndarray
    dx_r: np.ndarray
    ddx_r: np.ndarray
    positions: np.ndarray


def floor_calls(
    controller: Controller, reads: bool = True
) -> Callable[[BenchState, tuple[int, ...], tuple[int, ...]], None]:
    """A function making the Pinocchio and coal calls of one ``controller.step`` at a state.

    They are: the six algorithms and two Jacobian reads of the per-step terms
    (:mod:`vffnull.dynamics.terms`), ``pin.difference`` for q_err, and for the field
    ``updateGeometryPlacements``, the obstacles' (and their cores') placements, the one
    ``computeDistances`` over
    the cheap pairs (primitives and mesh hulls) and one ``computeDistance`` per mesh pair the
    step queried at that state (the second argument, from ``ForceField.last_pairs``). With
    ``reads``, also the binding calls that read the results: every pair's ``min_distance``,
    ``data.J``, and the normal and both witness points of the pairs whose force the step
    computed (the third argument, from :func:`read_pairs`).
    """
    model = controller.robot.model
    data = model.createData()
    tip = controller.robot.tip_id
    q_rest = controller.q_rest
    field = controller.field
    gm = field.geometry_model if field is not None else None
    gd = field.geometry_data if field is not None else None
    placements = list(field._placements) if field is not None else []  # (cores' too)
    results = list(field._results) if field is not None else []
    cheap = set(field._cheap_pairs) if field is not None else set()

    def calls(state: BenchState, pairs: tuple[int, ...], read: tuple[int, ...]) -> None:
        q, v = state.q, state.v
        pin.computeJointJacobiansTimeVariation(model, data, q, v)
        pin.updateFramePlacement(model, data, tip)
        pin.crba(model, data, q)
        pin.computeMinverse(model, data, q)
        pin.computeCoriolisMatrix(model, data, q, v)
        pin.computeGeneralizedGravity(model, data, q)
        pin.getFrameJacobian(model, data, tip, _LWA)
        pin.getFrameJacobianTimeVariation(model, data, tip, _LWA)
        pin.difference(model, q_rest, q)
        if gm is not None and gd is not None and placements:
            pin.updateGeometryPlacements(model, data, gm, gd)
            for o, placement in placements:
                placement.translation = state.positions[o]
            pin.computeDistances(gm, gd)
            for k in pairs:
                if k not in cheap:
                    pin.computeDistance(gm, gd, k)
            if reads:
                for r in results:
                    r.min_distance  # noqa: B018 (the binding call is what is timed)
                data.J  # noqa: B018
                for k in read:
                    r = results[k]
                    r.normal  # noqa: B018
                    r.getNearestPoint1()
                    r.getNearestPoint2()

    return calls


def plant_floor_calls(plant: Plant) -> Callable[[BenchState, np.ndarray], None]:
    """A function making the Pinocchio calls of one ``plant.step`` (no external force): four
    ``aba`` and four ``integrate``, at a state and a torque tau [N m], (n,)."""
    model, data = plant.model, plant.data
    aba, integrate = pin.aba, pin.integrate

    def calls(state: BenchState, tau: np.ndarray) -> None:
        q, v = state.q, state.v
        aba(model, data, q, v, tau)
        integrate(model, q, v)
        aba(model, data, q, v, tau)
        integrate(model, q, v)
        aba(model, data, q, v, tau)
        integrate(model, q, v)
        aba(model, data, q, v, tau)
        integrate(model, q, v)

    return calls


def read_pairs(field: ForceField, result: FieldResult) -> tuple[int, ...]:
    """The coal pairs whose normal and witness points the step that made ``result`` read.

    Call it right after the step (it looks at the field's distance results): for each pair of
    a link and an obstacle with a force, the nearest of the link's objects queried then.
    """
    state = result.pair_states()
    if state is None:
        raise ValueError("read_pairs needs a result whose arrays were not read yet")
    queried = set(field.last_pairs)
    out = []
    for g in np.flatnonzero(state == ACTIVE):
        ks = [k for k, _ in field._plan[g] if k in queried]
        out.append(min(ks, key=lambda k: field._results[k].min_distance))
    return tuple(out)
