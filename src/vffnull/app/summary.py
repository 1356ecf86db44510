"""The summary of a run: the figures a user checks first (summary.json)."""

from __future__ import annotations

import math
from importlib.metadata import PackageNotFoundError, version
from typing import TYPE_CHECKING, Any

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


def _num(x: float) -> float | None:
    """JSON-friendly: None for nan, keep inf as a large sentinel-free float."""
    x = float(x)
    return None if math.isnan(x) else x


def compute_summary(run: Run, result: SimulationResult) -> dict[str, Any]:
    """The summary of a run.

    Tracking errors are over every control tick (not only the logged ones): [m]; torques [N m];
    clearances [m] (inf without obstacles, negative for penetration); leakage [m/s^2].
    """
    m = result.metrics
    per_link = {
        name: _num(value)
        for name, value in zip(run.field.link_names, m.min_clearance_per_link, strict=True)
    }
    finite = [v for v in per_link.values() if v is not None and math.isfinite(v)]
    scen = run.scenario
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
        "final_tracking_error_m": _num(m.final_error),
        "max_tracking_error_after_settle_m": _num(m.max_error_after_settle),
        "settle_time_s": scen.metrics.settle_time,
        "rms_tracking_error_m": _num(m.rms_error),
        "min_clearance_m": min(finite) if finite else None,
        "min_clearance_per_link_m": per_link,
        "max_abs_torque_Nm": _num(m.max_abs_torque),
        "max_abs_field_torque_Nm": _num(m.max_abs_field_torque),
        "max_task_leakage": _num(m.max_leakage),
        "min_jacobian_singular_value": _num(m.min_sigma),
        "wall_time_s": result.wall_time,
        "first_tick_wall_s": result.first_tick_time,
        # after the first tick, which may load or compile the numba kernels
        "real_time_factor": result.real_time_factor,
        "versions": package_versions(),
    }
