"""The summary of a run: the figures a user checks first (summary.json).

Every value is strict JSON: a figure that does not exist for a run is None (``null``), never
NaN or infinity. Which figures can be None, and when, is listed in the README's table of
summary keys: e.g. the minimum clearance of a run without obstacles, the error after
settling of a run that ends before ``settle_time``, every tick figure of a run stopped before
its first tick.
"""

from __future__ import annotations

import math
from importlib.metadata import PackageNotFoundError, version
from typing import TYPE_CHECKING, Any

from vffnull.model.meshes import links_without_collision

if TYPE_CHECKING:
    from vffnull.app.run import Run
    from vffnull.sim.simulator import SimulationResult

__all__ = ["compute_summary", "package_versions"]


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


def _links_without_collision(run: Run) -> tuple[str, ...]:
    """The moving links drawn without the geometry the field measures (none with
    ``field.geometry = "visual"``)."""
    robot = run.field.robot
    return links_without_collision(robot.model, robot.collision_model, robot.visual_model)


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
        "simulated_s": result.sim_time,
        "control_rate_hz": scen.controller.rate_hz,
        "plant_dt_s": scen.sim.dt,
        "steps": result.ticks,
        "status": result.status,
        "error": result.error,
        "field_enabled": run.field.params.enabled,
        "obstacles": [o.name for o in run.obstacles],
        "links_without_collision": list(_links_without_collision(run)),
        "final_tracking_error_m": tick_figure(m.final_error),
        "max_tracking_error_after_settle_m": (_num(m.max_error_after_settle) if settled else None),
        "settle_time_s": scen.metrics.settle_time,
        "rms_tracking_error_m": tick_figure(m.rms_error),
        "min_clearance_m": min(finite) if finite else None,
        "min_clearance_per_link_m": per_link,
        "max_abs_torque_Nm": tick_figure(m.max_abs_torque),
        "max_abs_field_torque_Nm": tick_figure(m.max_abs_field_torque),
        "max_task_leakage": tick_figure(m.max_leakage),
        # joint and torque limits: None without limited joints, without effort limits, or
        # without a saturated tick
        "min_joint_limit_margin": tick_figure(m.min_joint_limit_margin),
        "joint_limit_violation_s": m.joint_limit_violation_s,
        "max_torque_ratio": tick_figure(m.max_torque_ratio),
        "torque_saturated_s": m.torque_saturated_s,
        "max_saturated_task_leakage": tick_figure(m.max_saturated_leakage),
        "min_jacobian_singular_value": tick_figure(m.min_sigma),
        "wall_time_s": result.wall_time,
        "first_tick_wall_s": result.first_tick_time,
        # after the first tick, which may load or compile the numba kernels
        "real_time_factor": _num(result.real_time_factor),
        "versions": package_versions(),
    }
