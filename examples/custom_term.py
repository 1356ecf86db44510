"""A null-space term of your own: a spring that pulls one joint toward an angle you choose.

A term is any object with a ``name`` and a ``torque(ctx)`` method returning n joint torques
[N m]; the controller adds it to its own terms (the impedance toward ``q_rest``, the field)
and passes the sum through the null space of the task, so the term can move the arm's body
but never its tip. This script runs a scenario twice, without and with the spring, and prints
what changes (the joint's final angle) and what does not: the task leakage (the tip
acceleration that the null-space torques cause, at each tick) stays at rounding level, and
the tip error changes only by the sampled loop's effect (the torque is held over 1 ms while
the two runs' arms move differently).

    python examples/custom_term.py                    # paper case 1, spring on joint2
    python examples/custom_term.py --joint joint3 --angle -1.0 --duration 5
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

import vffnull


class JointSpring:
    """tau_j = -k (theta_j - angle) - c v_j on one joint [N m], zero on the others.

    Args:
        robot: The robot the controller drives (it says where the joint's q and v are).
        joint: The joint's name.
        angle: The angle the spring pulls toward [rad].
        k: Stiffness [N m/rad].
        c: Damping [N m s/rad].
    """

    name = "joint_spring"

    def __init__(self, robot: vffnull.Robot, joint: str, angle: float, k: float, c: float) -> None:
        if joint not in robot.joint_names:
            raise vffnull.ModelError(f"no joint {joint!r}; joints: {', '.join(robot.joint_names)}")
        self.info = robot.joints[robot.joint_names.index(joint)]
        self.angle, self.k, self.c = angle, k, c

    def torque(self, ctx: vffnull.StepContext) -> np.ndarray:
        i, iv = self.info.idx_q, self.info.idx_v
        if self.info.kind == "continuous":  # q holds (cos, sin)
            theta = float(np.arctan2(ctx.q[i + 1], ctx.q[i]))
        else:
            theta = float(ctx.q[i])
        tau = np.zeros_like(ctx.v)
        tau[iv] = -self.k * (theta - self.angle) - self.c * ctx.v[iv]
        return tau


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="paper_case1", help="a file or a shipped name")
    parser.add_argument("--duration", type=float, default=3.0, help="simulated time [s]")
    parser.add_argument("--joint", default="joint2", help="the joint the spring acts on")
    parser.add_argument("--angle", type=float, default=0.6, help="its target angle [rad]")
    parser.add_argument("--k", type=float, default=20.0, help="stiffness [N m/rad]")
    parser.add_argument("--c", type=float, default=5.0, help="damping [N m s/rad]")
    args = parser.parse_args()

    try:
        scenario = vffnull.load_scenario(args.scenario).with_duration(args.duration)
        plain = vffnull.build_run(scenario)
        spring = JointSpring(plain.robot, args.joint, args.angle, args.k, args.c)
        rows = {}
        for label, run in (
            ("without", plain),
            ("with", vffnull.build_run(scenario, extra_terms=[spring])),
        ):
            out = vffnull.run_scenario(run)  # nothing written
            angles = out.result.series["joint_angles"][-1]  # [rad] at the end of the run
            rows[label] = (
                out.summary["status"],
                float(angles[plain.robot.joint_names.index(args.joint)]),
                out.summary["final_tracking_error_m"],
                out.summary["max_task_leakage"],
            )
    except vffnull.VffnullError as exc:  # e.g. a joint name that is not one: one line
        sys.exit(f"custom_term.py: error: {exc}")
    print(
        f"{scenario.name}, {args.duration:g} s; spring on {args.joint} toward {args.angle:g} rad "
        f"(k = {args.k:g} N m/rad, c = {args.c:g} N m s/rad), in the null space"
    )
    header = ("spring", "status", "final angle [rad]", "tip error [m]", "leakage")
    print("{:<8} {:<8} {:>18} {:>14} {:>9}".format(*header))
    for label, (status, angle, error, leakage) in rows.items():
        print(f"{label:<8} {status:<8} {angle:>18.4f} {error:>14.3g} {leakage:>9.1e}")
    moved = rows["with"][1] - rows["without"][1]
    tip = abs(rows["with"][2] - rows["without"][2])
    leak = max(rows["with"][3], rows["without"][3])
    print(
        f"the spring moved {args.joint} by {moved:+.4f} rad; the tip error changed by {tip:.1e} m"
    )
    print(f"(the sampled loop's effect: the leakage stays at {leak:.1e} m/s^2)")


if __name__ == "__main__":
    main()
