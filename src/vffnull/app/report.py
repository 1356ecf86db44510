"""What ``vffnull run`` tells the terminal: the summary, the run's status, and its exit code
(the progress bar is :mod:`vffnull.app.progress`).

Every text that comes from the user's files (names, paths, error messages) goes through
:func:`vffnull.app.terminal.printable`.
"""

from __future__ import annotations

import sys
from typing import Any

from vffnull.app.interrupts import Interrupts
from vffnull.app.terminal import printable
from vffnull.dynamics.singularity import SingularityPolicy

__all__ = [
    "EXIT_CODES",
    "EXIT_DIVERGED",
    "EXIT_OK",
    "EXIT_USER_ERROR",
    "exit_code",
    "fmt",
    "format_summary",
    "report_status",
    "show_warning",
]

EXIT_OK = 0
EXIT_USER_ERROR = 2
EXIT_DIVERGED = 3
EXIT_CODES = {"ok": EXIT_OK, "diverged": EXIT_DIVERGED, "failed": EXIT_DIVERGED}
"""Exit code of each run status; ``"interrupted"`` exits with 128 + the signal's number."""


def exit_code(s: dict, interrupts: Interrupts) -> int:
    """The status's code; a signal received meanwhile wins, then a failed output."""
    code = interrupts.exit_code()
    if code is not None:
        return code
    if s["status"] == "interrupted":
        return 130
    code = EXIT_CODES.get(s["status"], EXIT_DIVERGED)
    if code == EXIT_OK and (s.get("figures_error") or s.get("replay_error")):
        return EXIT_USER_ERROR
    return code


def report_status(s: dict, interrupts: Interrupts) -> None:
    """One line on stderr for a run that did not end well, or whose outputs are incomplete."""
    status, error = s["status"], printable(s.get("error") or "")
    if status == "diverged":
        print(f"vffnull: run diverged: {error}", file=sys.stderr)
    elif status == "failed":
        print(f"vffnull: run failed: {error}", file=sys.stderr)
    elif status == "interrupted":
        what = interrupts.signal_name or "interrupt"
        print(
            f"vffnull: interrupted ({what}) at t = {s['simulated_s']:.3f} s; the data "
            f"computed until then is in {printable(s['out_dir'])}",
            file=sys.stderr,
        )
    elif interrupts.signal_name is not None:
        print(
            f"vffnull: interrupted ({interrupts.signal_name}) after the run; its outputs "
            f"are complete in {printable(s['out_dir'])}",
            file=sys.stderr,
        )
    # (after a divergence the limits' figures are those of the blow-up: its line says it all)
    for line in limit_warnings(s) if status != "diverged" else []:
        print(f"vffnull: warning: {line}", file=sys.stderr)
    # (an error, exit 2, for a run that ended well; beside a run's own failure, a warning)
    kind = "error" if status == "ok" else "warning"
    for key, name in (("figures_error", "figures"), ("replay_error", "replay.html")):
        if s.get(key):
            print(
                f"vffnull: {kind}: {name}: {printable(s[key])} (the other outputs are written)",
                file=sys.stderr,
            )


def limit_warnings(s: dict) -> list[str]:
    """What a run did beyond the URDF's limits or near a singularity (its summary's figures),
    one line each: effort limits exceeded, joints beyond their range (the plant clamps
    neither), the task Jacobian below the damping threshold."""
    out = []
    ratio = s.get("max_torque_ratio")
    if isinstance(ratio, float) and ratio > 1.0 + 1e-9:
        joint = s.get("max_torque_ratio_joint")
        at = f" (at joint {printable(joint)!r})" if isinstance(joint, str) else ""
        out.append(
            f"the torque exceeded the URDF's effort limits, up to {ratio:.3g} times{at}; "
            'controller.torque_limit = "urdf" saturates it at those limits'
        )
    beyond = s.get("joint_limit_violation_s")
    margin = s.get("min_joint_limit_margin")
    # (a joint beyond its limit only at the run's last tick, whose interval is not run, has a
    # negative margin and no time beyond: the margin decides)
    if isinstance(beyond, float) and isinstance(margin, float) and margin < 0.0:
        advice = (
            "the joint-limit term did not hold them: raise [joint_limits] gain or margin; a "
            "limit the task itself needs cannot be kept"
            if s.get("joint_limits_enabled")
            else "[joint_limits] enabled = true keeps the joints away from them"
        )
        joint, unit = s.get("min_joint_limit_margin_joint"), s.get("min_joint_limit_margin_unit")
        unit = unit if isinstance(unit, str) else "rad or m"
        how_far = (
            f"the farthest {printable(joint)!r}, by {-margin:.3g} {unit}"
            if isinstance(joint, str)
            else f"by up to {-margin:.3g} {unit}"
        )
        when = f"for {beyond:.3g} s" if beyond > 0.0 else "at the run's last tick"
        out.append(f"a joint was beyond its URDF limits {when}, {how_far} ({advice})")
    saturated = s.get("torque_saturated_s")
    if isinstance(saturated, float) and saturated > 0.0:
        leak = s.get("max_saturated_task_leakage")
        lost = f", task leakage up to {leak:.3g} m/s^2" if isinstance(leak, float) else ""
        out.append(
            f"the torque was saturated at controller.torque_limit for {saturated:.3g} s of "
            f"{s.get('simulated_s', 0.0):.3g} s: the tip does not follow the law meanwhile"
            f"{lost}"
        )
    settled = s.get("max_tracking_error_after_settle_m")
    if s.get("joint_dynamics") == "urdf" and isinstance(settled, float) and settled > 1e-3:
        out.append(
            f"the tip error after settling reached {settled:.3g} m with sim.joint_dynamics = "
            "'urdf': the URDF's damping and friction act on the plant, which the law does not "
            "model (stiffer gains reject more of them)"
        )
    sigma = s.get("min_jacobian_singular_value")
    threshold = SingularityPolicy().threshold
    if isinstance(sigma, float) and sigma < threshold:
        out.append(
            f"the task Jacobian came near a singularity (smallest singular value {sigma:.2g} "
            f"m/rad, below {threshold:g}): the law was damped there and the tip followed its "
            'reference only approximately (robot.singularity = "raise" stops the run instead)'
        )
    return out


def fmt(x: object, spec: str = ".3g", unit: str = "") -> str:
    """``x`` formatted, followed by `` unit``; ``"-"`` alone (no unit) when it is None."""
    if x is None:
        return "-"
    return format(x, spec) + (f" {unit}" if unit else "")


def format_summary(s: dict) -> str:
    first = s.get("first_tick_wall_s") or 0.0
    compile_note = f" incl. {first:.1f} s of kernel loading" if first >= 1.0 else ""
    assembly = s.get("assembly_wall_s") or 0.0
    if assembly >= 1.0:  # (a cold numba cache compiles most of the kernels there)
        compile_note += f", after {assembly:.1f} s of assembly"
    name, robot, task = printable(s["scenario"]), printable(s["robot"]), printable(s["task"])
    rows = [
        ("final tip error", fmt(s["final_tracking_error_m"], unit="m")),
        (
            f"max tip error after {s['settle_time_s']:g} s",
            fmt(s["max_tracking_error_after_settle_m"], unit="m"),
        ),
        ("rms tip error", fmt(s["rms_tracking_error_m"], unit="m")),
        ("min clearance", fmt(s["min_clearance_m"], unit="m")),
        (
            "max |tau|, |tau_e|",
            f"{fmt(s['max_abs_torque_Nm'], unit='N m')}, "
            f"{fmt(s['max_abs_field_torque_Nm'], unit='N m')}",
        ),
        ("max task leakage", fmt(s["max_task_leakage"], unit="m/s^2")),
        ("outputs in", printable(s["out_dir"])),
    ]
    # (labels padded to the longest, at least 24 columns: a long settle time keeps a gap)
    width = max(24, *(len(label) + 1 for label, _ in rows))
    lines = [
        f"scenario {name}: {s['status']}  ({robot}, task {task}, "
        f"{s['steps']} steps, {s['wall_time_s']:.1f} s wall{compile_note}, "
        f"x{fmt(s['real_time_factor'])} real time)",
        *(f"  {label.ljust(width)} {value}" for label, value in rows),
    ]
    return "\n".join(lines)


def show_warning(message: Warning | str, category: type[Warning], *args: Any, **kw: Any) -> None:
    """Python warnings as one printable line each (``vffnull: warning: ...``)."""
    print(f"vffnull: warning: {printable(message)}", file=sys.stderr)
