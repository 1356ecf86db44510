"""The summary of a run: the figures a user checks first (summary.json).

Every value is strict JSON: a figure that does not exist for a run is None (``null``), never
NaN or infinity. Which figures can be None, and when, is listed in the README's table of
summary keys: e.g. the minimum clearance of a run without obstacles, the error after
settling of a run that ends before ``settle_time``, every tick figure of a run stopped before
its first tick.
"""

from __future__ import annotations

import dataclasses
import math
from importlib.metadata import PackageNotFoundError, version
from typing import TYPE_CHECKING, Any

import numpy as np

from vffnull.dynamics.terms import TermsComputer
from vffnull.model.joints import POSITION_UNITS
from vffnull.model.meshes import links_without_collision

if TYPE_CHECKING:
    from vffnull.app.run import Run
    from vffnull.sim.simulator import SimulationResult

__all__ = ["compute_null_space_share", "compute_summary", "package_versions"]


def package_versions() -> dict[str, str]:
    """Versions of vffnull and the libraries it computes with."""
    out = {}
    for name in ("vffnull", "pin", "coal", "numpy", "scipy", "numba", "meshcat"):
        try:
            out[name] = version(name)
        except PackageNotFoundError:
            out[name] = "not installed"
    return out


def _num(x: float | None) -> float | None:
    """The figure, or None where it does not exist (None, NaN or infinite)."""
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


def _unit(run: Run, joint: str | None) -> str | None:
    """The unit of a joint's position: "m" for a prismatic joint, "rad" otherwise (None
    without a joint)."""
    if joint is None:
        return None
    kinds = {j.name: j.kind for j in run.robot.joints}
    return POSITION_UNITS.get(kinds.get(joint, ""), "rad")


def _links_without_collision(run: Run) -> tuple[str, ...]:
    """The moving links drawn without the geometry the field measures (none with
    ``field.geometry = "visual"``)."""
    robot = run.field.robot
    return links_without_collision(robot.model, robot.collision_model, robot.visual_model)


def compute_null_space_share(
    M_inv: np.ndarray, J: np.ndarray, J_point: np.ndarray, force: np.ndarray
) -> float | None:
    """The share of a force's effect on a point that the null space realises.

    With a = J_point^T f the force's joint torque, the unprojected torque gives the point the
    acceleration J_point M^-1 a, the null-space projected one (J_N#^T J_N^T a, as the field's
    torque acts) J_point J_N Xi^-1 J_N^T a; their components along f are a^T M^-1 a and
    a^T (M^-1 - M^-1 J^T Lambda J M^-1) a (= a^T J_N Xi^-1 J_N^T a, whatever the basis).

    Args:
        M_inv: The inverse mass matrix, (n, n).
        J: The task Jacobian [m/rad], (m, n).
        J_point: The point's translational Jacobian [m/rad], (3, n).
        force: The force [N], (3,).

    Returns:
        Their ratio, in [0, 1] (dimensionless): 0 when the null space cannot move the point
        along f at all, 1 when the task takes nothing of it; None when f moves nothing.
    """
    a = J_point.T @ force
    JM = J @ M_inv
    full = float(a @ M_inv @ a)
    if not full > 0.0:
        return None
    task = np.linalg.lstsq(JM @ J.T, JM @ a, rcond=1e-12)[0]
    null = full - float((JM @ a) @ task)
    return min(max(null / full, 0.0), 1.0)


def _null_space_shares(run: Run, result: SimulationResult) -> dict[str, float | None]:
    """Each link's field force-weighted mean of :func:`compute_null_space_share` over the
    logged ticks with the link within eta0 (with the field off, of the force it would
    apply); None for a link never within eta0."""
    field = run.field
    names = field.link_names
    series = result.series
    if not len(names) or not run.obstacles or not len(series.get("t", ())):
        return dict.fromkeys(names)
    params = dataclasses.replace(field.params, enabled=True)
    eta, p_link = series["eta"], series["witness_link"]
    direction = p_link - series["witness_obstacle"]
    direction = np.where((eta < 0.0)[..., None], -direction, direction)
    within = (eta <= params.eta0) & (np.linalg.norm(direction, axis=-1) > 0.0)
    weight, total = np.zeros(len(names)), np.zeros(len(names))
    terms = TermsComputer(field.robot)
    zero_v = np.zeros(field.robot.nv)
    for k in np.flatnonzero(within.any(axis=(1, 2))):
        t = terms.compute(series["q"][k], zero_v)
        for i, o in zip(*np.nonzero(within[k]), strict=True):
            unit = direction[k, i, o] / np.linalg.norm(direction[k, i, o])
            Jp = field.point_jacobian(terms.data, int(i), p_link[k, i, o])
            # (the share is the direction's: the magnitude only weighs it, so that a force
            # of 1e200 N does not overflow the products)
            share = compute_null_space_share(t.Minv, t.J, Jp, unit)
            if share is not None:
                w = params.force_magnitude(float(eta[k, i, o]))
                weight[i] += w
                total[i] += w * share
    return {n: (_num(total[i] / weight[i]) if weight[i] > 0 else None) for i, n in enumerate(names)}


def compute_summary(run: Run, result: SimulationResult) -> dict[str, Any]:
    """The summary of a run.

    Tracking errors are over every control tick (not only the logged ones): [m]; torques [N m];
    clearances [m] (None without obstacles, negative for penetration); leakage [m/s^2].
    Figures that do not exist for this run are None (see the module docstring).
    """
    m = result.metrics
    per_link = {
        name: _num(value)
        for name, value in zip(run.field.link_names, m.min_clearance_per_link, strict=True)
    }
    finite = [v for v in per_link.values() if v is not None]
    scen = run.scenario
    ticked = result.ticks > 0
    # the error after settling exists if a tick counted in the metrics came at or after
    # settle_time (tick k is at t = k * period, as the simulator computes it)
    last_tick_t = (result.ticks - 1) * scen.controller.period
    settled = ticked and last_tick_t >= scen.metrics.settle_time

    def tick_figure(x: float) -> float | None:
        return _num(x) if ticked else None

    return {
        "scenario": scen.name,
        "scenario_file": scen.source,
        "description": scen.description,
        "robot": run.robot.name,
        "tip": run.robot.tip,
        "task": run.robot.task.axes,
        "nq": run.robot.nq,
        "nv": run.robot.nv,
        "task_dim": run.robot.task.dim,
        "redundancy": run.robot.redundancy,
        "duration_s": scen.duration,
        "simulated_s": round(result.sim_time, 9),  # (k times the period: no float tail)
        "control_rate_hz": scen.controller.rate_hz,
        "plant_dt_s": scen.sim.dt,
        "plant": scen.sim.plant,
        "steps": result.ticks,
        "status": result.status,
        "error": result.error,
        "field_enabled": run.field.params.enabled,
        "joint_limits_enabled": scen.joint_limits.enabled,
        "joint_dynamics": scen.sim.joint_dynamics,
        "obstacles": [o.name for o in run.obstacles],
        "links_without_collision": list(_links_without_collision(run)),
        "final_tracking_error_m": tick_figure(m.final_error),
        "max_tracking_error_after_settle_m": (_num(m.max_error_after_settle) if settled else None),
        "settle_time_s": scen.metrics.settle_time,
        "rms_tracking_error_m": tick_figure(m.rms_error),
        "min_clearance_m": min(finite) if finite else None,
        "min_clearance_per_link_m": per_link,
        "field_null_space_share_per_link": _null_space_shares(run, result),
        "max_abs_torque_Nm": tick_figure(m.max_abs_torque),
        "max_abs_field_torque_Nm": tick_figure(m.max_abs_field_torque),
        "max_task_leakage": tick_figure(m.max_leakage),
        # joint and torque limits: None without limited joints, without effort limits, or
        # without a saturated tick
        "min_joint_limit_margin": tick_figure(m.min_joint_limit_margin),
        "min_joint_limit_margin_joint": m.joint_limit_worst_joint if ticked else None,
        "min_joint_limit_margin_unit": _unit(run, m.joint_limit_worst_joint) if ticked else None,
        "joint_limit_violation_s": m.joint_limit_violation_s,
        "max_torque_ratio": tick_figure(m.max_torque_ratio),
        "max_torque_ratio_joint": m.torque_ratio_joint if ticked else None,
        "torque_saturated_s": m.torque_saturated_s,
        "max_saturated_task_leakage": tick_figure(m.max_saturated_leakage),
        "min_jacobian_singular_value": tick_figure(m.min_sigma),
        "wall_time_s": result.wall_time,
        "assembly_wall_s": run.assembly_time,
        "first_tick_wall_s": result.first_tick_time,
        # after the first tick, which may load or compile the numba kernels
        "real_time_factor": _num(result.real_time_factor),
        "versions": package_versions(),
    }
