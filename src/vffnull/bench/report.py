"""The report of ``vffnull bench``: the machine, the issue's targets and the printed table."""

from __future__ import annotations

import os
import platform
from pathlib import Path
from typing import Any

__all__ = ["TARGETS", "format_report", "machine", "targets_met"]

#: the ratios ``vffnull bench`` checks (the step's and the simulated tick's cost against their
#: library calls, and the naive law's against the step's); absolute times are reported only
TARGETS = {
    "step_over_floor_max": 3.0,
    "naive_over_step_min": 5.0,
    "sim_tick_over_floor_max": 3.0,
}


def machine() -> dict[str, Any]:
    """CPU model, core count, OS and Python of this machine."""
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "system": f"{platform.system()} {platform.release()}",
        "python": platform.python_version(),
    }


def targets_met(robots: dict[str, dict[str, Any]]) -> dict[str, bool]:
    """Which of the issue's targets the figures meet."""
    out: dict[str, bool] = {}
    for name, r in robots.items():
        out[f"{name}_step_over_floor<={TARGETS['step_over_floor_max']:g}"] = (
            r["step_over_floor"] <= TARGETS["step_over_floor_max"]
        )
        out[f"{name}_naive_over_step>={TARGETS['naive_over_step_min']:g}"] = (
            r["naive_over_step"] >= TARGETS["naive_over_step_min"]
        )
        out[f"{name}_sim_tick_over_floor<={TARGETS['sim_tick_over_floor_max']:g}"] = (
            r["sim_tick_over_floor"] <= TARGETS["sim_tick_over_floor_max"]
        )
    return out


def format_report(report: dict[str, Any]) -> str:
    lines = [
        f"vffnull bench on {report['machine']['cpu']} ({report['machine']['cores']} cores), "
        f"{report['calls']} timed calls per figure",
        f"{'robot':12s} {'step med':>9s} {'step p99':>9s} {'floor':>8s} {'naive':>8s} "
        f"{'step/floor':>10s} {'naive/step':>10s} {'sim RTF':>8s}",
    ]
    for name, r in report["robots"].items():
        lines.append(
            f"{name:12s} {r['step_us_median']:8.1f}u {r['step_us_p99']:8.1f}u "
            f"{r['floor_us_median']:7.1f}u {r['naive_us_median']:7.1f}u "
            f"{r['step_over_floor']:10.2f} {r['naive_over_step']:10.2f} "
            f"{r['sim_real_time_factor']:7.1f}x"
        )
    lines.append("(u = microseconds; medians unless marked p99)")
    algorithms = ", ".join(
        f"{name} {r['floor_algorithms_us_median']:.1f}u" for name, r in report["robots"].items()
    )
    lines.append(f"floor without the binding calls that read results: {algorithms}")
    for name, r in report["robots"].items():
        lines.append(
            f"{name} sim: {r['sim_tick_us']:.1f}u a tick; its library calls alone "
            f"{r['sim_floor_us_median']:.1f}u, i.e. at most "
            f"{r['sim_floor_real_time_factor']:.1f}x real time with no code between them; "
            f"tick / floor {r['sim_tick_over_floor']:.2f} (timed around each run)"
        )
    for key, ok in report["targets_met"].items():
        lines.append(f"  target {key}: {'met' if ok else 'NOT met'}")
    return "\n".join(lines)
